// The server's saved maps (SearchService.SaveMap and ListMaps; StartSearch with
// MAP_MODE_KNOWN, paper §VIII-B "known map"): one known-map archive
// (offboard/world_model/known_map.h) per directory MAPS_DIR/NAME, where MAPS_DIR is
// avs-server's --maps-dir and NAME a plain name (service::IsValidMapName).
//
// Saving is atomic from a reader's view, in this process or any other: the archive is
// written into a hidden directory inside MAPS_DIR (".NAME.saving-PID-N", names never
// start with '.', so it is never listed or loaded) and renamed into place — with
// renameat2(RENAME_NOREPLACE) for a new name (of two saves racing for one name, one
// wins and the other gets ALREADY_EXISTS), with renameat2(RENAME_EXCHANGE) over an
// existing archive, whose old files are removed afterwards. A new name appears with its
// whole archive or not at all; a replacement swaps whole directories in one step. Within
// this process a load (Read) and a replacement are serialised, so a load reads one
// archive from start to end. (Another process reading the archive file by file while it
// is replaced could see files vanish or read across the swap: load a live server's maps
// through it.) A save that fails leaves nothing behind but what it could not remove.
//
// Thread-safe.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <shared_mutex>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "offboard/world_model/known_map.h"

namespace avs::offboard::app {

struct SavedMapFiles {
  std::string path;  // MAPS_DIR/NAME
  std::vector<std::pair<std::string, uint64_t>> files;  // name in the archive, size in bytes (by name)
  uint64_t total_bytes = 0;
  bool replaced = false;  // an archive of the name existed and was replaced
};

struct SavedMapEntry {
  std::string name;
  uint64_t total_bytes = 0;
  // The archive's manifest, or why it does not parse ("file:line:col: key: what").
  absl::StatusOr<world_model::KnownMapManifest> manifest = absl::UnknownError("not read");
};

class MapStore {
 public:
  // `dir`: an existing, writable directory (FinalizeServerConfig makes sure of it).
  explicit MapStore(std::string dir);

  const std::string& dir() const { return dir_; }
  // MAPS_DIR/NAME; InvalidArgument for a bad name.
  absl::StatusOr<std::string> PathOf(const std::string& name) const;

  // Saves an archive as `name`: `write` fills the (new, empty) directory it is given —
  // WorldModel::SaveKnownMap — and its errors are the result. InvalidArgument for a bad
  // name, AlreadyExists if `name` is saved and `overwrite` is false (checked before
  // `write` runs and again, atomically, when the archive is moved into place), Internal
  // when the directory cannot be made or renamed.
  absl::StatusOr<SavedMapFiles> Save(const std::string& name, bool overwrite,
                                     const std::function<absl::Status(const std::string& dir)>& write);

  // Runs `read` on the archive's directory, replacements held off meanwhile; its status is
  // the result. InvalidArgument for a bad name, NotFound for a name not saved (naming the
  // maps directory).
  absl::Status Read(const std::string& name, const std::function<absl::Status(const std::string& dir)>& read) const;

  // Every saved map (a directory with a valid name), by name, with its manifest.
  std::vector<SavedMapEntry> List() const;

 private:
  const std::string dir_;
  // Shared by Read, exclusive while an archive is swapped and its old files removed.
  mutable std::shared_mutex swap_mu_;
  std::atomic<uint64_t> next_temp_{1};
};

}  // namespace avs::offboard::app
