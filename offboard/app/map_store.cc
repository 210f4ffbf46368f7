#include "offboard/app/map_store.h"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "offboard/service/search_service.h"

namespace avs::offboard::app {
namespace {

namespace fs = std::filesystem;

enum class Rename { kNoReplace, kExchange };

// renameat2 with a fallback where the file system does not support its flags: a plain
// rename for a new name (after a check: not atomic against another process saving the
// same name then), and for an exchange a rename of the old archive aside first (readers
// then see no archive of the name for a moment, never a partial one).
int RenameDir(const std::string& from, const std::string& to, Rename how, const std::string& aside) {
  const unsigned flags = how == Rename::kNoReplace ? RENAME_NOREPLACE : RENAME_EXCHANGE;
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), flags) == 0) return 0;
  if (errno != EINVAL && errno != ENOSYS) return errno;
  if (how == Rename::kNoReplace) {
    std::error_code ec;
    if (fs::exists(to, ec)) return EEXIST;
    return std::rename(from.c_str(), to.c_str()) == 0 ? 0 : errno;
  }
  if (std::rename(to.c_str(), aside.c_str()) != 0) return errno;
  if (std::rename(from.c_str(), to.c_str()) != 0) {
    const int e = errno;
    (void)std::rename(aside.c_str(), to.c_str());
    return e;
  }
  // Leave the old archive where the caller removes it: at `from`.
  return std::rename(aside.c_str(), from.c_str()) == 0 ? 0 : errno;
}

void RemoveQuietly(const std::string& path) {
  std::error_code ec;
  fs::remove_all(path, ec);
  if (ec) std::fprintf(stderr, "avs-server: cannot remove '%s': %s\n", path.c_str(), ec.message().c_str());
}

}  // namespace

MapStore::MapStore(std::string dir) : dir_(std::move(dir)) {}

absl::StatusOr<std::string> MapStore::PathOf(const std::string& name) const {
  if (!service::IsValidMapName(name)) return absl::InvalidArgumentError(service::MapNameRule("name"));
  return (fs::path(dir_) / name).string();
}

absl::StatusOr<SavedMapFiles> MapStore::Save(const std::string& name, bool overwrite,
                                             const std::function<absl::Status(const std::string& dir)>& write) {
  absl::StatusOr<std::string> final_path = PathOf(name);
  if (!final_path.ok()) return final_path.status();
  std::error_code ec;
  const bool existed = fs::exists(*final_path, ec);
  if (existed && !overwrite) {
    return absl::AlreadyExistsError(
        absl::StrCat("a map named '", name, "' is saved already (in ", dir_, "); set overwrite to replace it"));
  }
  const uint64_t n = next_temp_++;
  const std::string temp = (fs::path(dir_) / absl::StrCat(".", name, ".saving-", ::getpid(), "-", n)).string();
  const std::string aside = (fs::path(dir_) / absl::StrCat(".", name, ".old-", ::getpid(), "-", n)).string();
  RemoveQuietly(temp);
  if (!fs::create_directory(temp, ec) || ec) {
    return absl::InternalError(absl::StrCat(temp, ": cannot create the directory: ", ec.message()));
  }
  if (absl::Status s = write(temp); !s.ok()) {
    RemoveQuietly(temp);
    return s;
  }
  SavedMapFiles out;
  out.path = *final_path;
  for (const fs::directory_entry& e : fs::directory_iterator(temp, ec)) {
    if (!e.is_regular_file(ec)) continue;
    const uint64_t size = e.file_size(ec);
    out.files.emplace_back(e.path().filename().string(), size);
    out.total_bytes += size;
  }
  std::sort(out.files.begin(), out.files.end());
  {
    std::unique_lock<std::shared_mutex> lock(swap_mu_);
    bool replace = overwrite && fs::exists(*final_path, ec);
    int err = RenameDir(temp, *final_path, replace ? Rename::kExchange : Rename::kNoReplace, aside);
    if ((err == EEXIST || err == ENOTEMPTY) && overwrite && !replace) {  // saved meanwhile by another process
      replace = true;
      err = RenameDir(temp, *final_path, Rename::kExchange, aside);
    }
    if (err == EEXIST || err == ENOTEMPTY) {
      RemoveQuietly(temp);
      return absl::AlreadyExistsError(
          absl::StrCat("a map named '", name, "' was saved meanwhile (in ", dir_, "); set overwrite to replace it"));
    }
    if (err != 0) {
      RemoveQuietly(temp);
      return absl::InternalError(absl::StrCat("cannot move the map into ", *final_path, ": ", std::strerror(err)));
    }
    out.replaced = replace;
    if (replace) RemoveQuietly(temp);  // the old archive, swapped out
  }
  return out;
}

absl::Status MapStore::Read(const std::string& name,
                            const std::function<absl::Status(const std::string& dir)>& read) const {
  absl::StatusOr<std::string> path = PathOf(name);
  if (!path.ok()) return path.status();
  std::shared_lock<std::shared_mutex> lock(swap_mu_);
  std::error_code ec;
  if (!fs::is_directory(*path, ec)) {
    return absl::NotFoundError(absl::StrCat("no saved map named '", name, "' in ", dir_, " (ListMaps lists them)"));
  }
  return read(*path);
}

std::vector<SavedMapEntry> MapStore::List() const {
  std::vector<SavedMapEntry> out;
  std::shared_lock<std::shared_mutex> lock(swap_mu_);
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir_, ec)) {
    const std::string name = e.path().filename().string();
    if (!service::IsValidMapName(name) || !e.is_directory(ec)) continue;
    SavedMapEntry entry;
    entry.name = name;
    for (const fs::directory_entry& f : fs::directory_iterator(e.path(), ec)) {
      if (f.is_regular_file(ec)) entry.total_bytes += f.file_size(ec);
    }
    const fs::path manifest = e.path() / world_model::kKnownMapManifestName;
    std::ifstream in(manifest, std::ios::binary);
    if (!in) {
      entry.manifest = absl::NotFoundError(absl::StrCat(manifest.string(), ": cannot open"));
    } else {
      std::ostringstream text;
      text << in.rdbuf();
      entry.manifest = world_model::ParseKnownMapManifest(text.str(), manifest.string());
    }
    out.push_back(std::move(entry));
  }
  std::sort(out.begin(), out.end(), [](const SavedMapEntry& a, const SavedMapEntry& b) { return a.name < b.name; });
  return out;
}

}  // namespace avs::offboard::app
