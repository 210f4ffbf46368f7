#include "onboard/recorder/recorder.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "onboard/common/status_macros.h"
#include "onboard/recorder/mcap/protobuf_schema.h"

namespace avs::onboard::recorder {
namespace {

namespace fs = std::filesystem;

// A failed file is not retried more often than this.
constexpr std::chrono::seconds kRetryPeriod{1};

// The number NNNN of `<prefix>-NNNN.mcap`, or -1.
int64_t FileNumber(const std::string& name, const std::string& prefix) {
  const std::string head = prefix + "-";
  const std::string tail = ".mcap";
  if (name.size() <= head.size() + tail.size() || !name.starts_with(head) || !name.ends_with(tail)) return -1;
  const std::string digits = name.substr(head.size(), name.size() - head.size() - tail.size());
  if (digits.size() < 4 || digits.size() > 9 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return -1;
  }
  return std::stoll(digits);
}

uint64_t FileSize(const std::string& path) {
  std::error_code ec;
  const uintmax_t size = fs::file_size(path, ec);
  return ec ? 0 : static_cast<uint64_t>(size);
}

}  // namespace

absl::Status ValidateRecorderOptions(const RecorderOptions& o) {
  auto bad = [](const std::string& what) { return absl::InvalidArgumentError(absl::StrCat("recorder.", what)); };
  if (o.directory.empty()) return bad("directory: must not be empty");
  if (o.prefix.empty() || o.prefix.find('/') != std::string::npos) {
    return bad(absl::StrCat("prefix: '", o.prefix, "' must be a non-empty file name part without '/'"));
  }
  if (o.chunk_bytes == 0) return bad("chunk_bytes: must be > 0");
  if (o.max_bytes < o.chunk_bytes) {
    return bad(absl::StrCat("max_bytes: ", o.max_bytes, " is smaller than chunk_bytes ", o.chunk_bytes));
  }
  if (o.queue_capacity == 0) return bad("queue_capacity: must be > 0");
  if (o.queue_capacity_bytes == 0) return bad("queue_capacity_bytes: must be > 0");
  if (!std::isfinite(o.flush_period_s) || o.flush_period_s <= 0) {
    return bad(absl::StrCat("flush_period_s: ", o.flush_period_s, " must be a positive number of seconds"));
  }
  return absl::OkStatus();
}

std::vector<std::string> ListRecordingFiles(const std::string& directory, const std::string& prefix) {
  std::vector<std::pair<int64_t, std::string>> found;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(directory, ec)) {
    const int64_t n = FileNumber(e.path().filename().string(), prefix);
    if (n >= 0 && e.is_regular_file(ec)) found.emplace_back(n, e.path().string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  for (auto& [n, path] : found) out.push_back(std::move(path));
  return out;
}

absl::StatusOr<std::unique_ptr<Recorder>> Recorder::Create(RecorderOptions options) {
  AVS_RETURN_IF_ERROR(ValidateRecorderOptions(options));
  std::error_code ec;
  fs::create_directories(options.directory, ec);
  if (ec || !fs::is_directory(options.directory)) {
    return absl::FailedPreconditionError(
        absl::StrCat("recorder.directory: cannot create ", options.directory, ": ", ec.message()));
  }
  if (::access(options.directory.c_str(), W_OK | X_OK) != 0) {
    return absl::PermissionDeniedError(absl::StrCat("recorder.directory: ", options.directory, " is not writable"));
  }
  uint32_t first = 0;
  for (const std::string& path : ListRecordingFiles(options.directory, options.prefix)) {
    first = std::max<uint32_t>(
        first, static_cast<uint32_t>(FileNumber(fs::path(path).filename().string(), options.prefix)) + 1);
  }
  return std::unique_ptr<Recorder>(new Recorder(std::move(options), first));
}

Recorder::Recorder(RecorderOptions options, uint32_t first_index)
    : options_(std::move(options)), next_index_(first_index) {}

Recorder::~Recorder() { (void)Close(); }

void Recorder::Start() {
  std::lock_guard<std::mutex> lock(mu_);
  if (started_ || closed_) return;
  started_ = true;
  thread_ = std::thread([this] { Run(); });
}

bool Recorder::Record(std::string_view topic, const google::protobuf::Message& message, uint64_t log_time_ns) {
  Item item;
  item.topic.assign(topic);
  item.descriptor = message.GetDescriptor();
  item.log_time_ns = log_time_ns;
  if (!message.SerializeToString(&item.data)) {  // only proto2 messages missing required fields
    dropped_write_error_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  const uint64_t bytes = item.data.size() + item.topic.size() + sizeof(Item);
  size_t depth = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (closed_ || stopping_) {
      dropped_closed_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    if (queue_.size() >= options_.queue_capacity || queued_bytes_ + bytes > options_.queue_capacity_bytes) {
      dropped_queue_full_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    queue_.push_back(std::move(item));
    queued_bytes_ += bytes;
    depth = queue_.size();
  }
  uint64_t high = queue_high_water_.load(std::memory_order_relaxed);
  while (depth > high && !queue_high_water_.compare_exchange_weak(high, depth, std::memory_order_relaxed)) {
  }
  if (depth == 1) wake_.notify_one();
  return true;
}

absl::Status Recorder::Flush() {
  Start();
  std::unique_lock<std::mutex> lock(mu_);
  if (closed_) return first_error_;
  const uint64_t generation = ++flush_requested_;
  wake_.notify_one();
  flushed_.wait(lock, [&] { return flush_done_ >= generation || closed_; });
  return flush_status_;
}

absl::Status Recorder::Close() {
  std::lock_guard<std::mutex> closing(close_mu_);
  Start();
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (closed_ && !thread_.joinable()) return first_error_;
    stopping_ = true;
  }
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
  std::lock_guard<std::mutex> lock(mu_);
  closed_ = true;
  flushed_.notify_all();
  return first_error_;
}

RecorderStats Recorder::stats() const {
  RecorderStats s;
  s.recorded = recorded_.load();
  s.dropped_queue_full = dropped_queue_full_.load();
  s.dropped_write_error = dropped_write_error_.load();
  s.dropped_closed = dropped_closed_.load();
  s.queue_high_water = queue_high_water_.load();
  s.bytes = bytes_.load();
  std::lock_guard<std::mutex> lock(mu_);
  s.files = files_.size();
  s.last_error = last_error_;
  return s;
}

std::vector<std::string> Recorder::files() const {
  std::lock_guard<std::mutex> lock(mu_);
  return files_;
}

void Recorder::NoteError(const absl::Status& s) {
  std::lock_guard<std::mutex> lock(mu_);
  last_error_ = s;
  if (first_error_.ok()) first_error_ = s;
}

void Recorder::UpdateBytes() { bytes_.store(finished_bytes_ + (writer_ ? writer_->data_bytes() : 0)); }

void Recorder::Run() {
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.flush_period_s));
  auto next_chunk_flush = std::chrono::steady_clock::now() + period;
  std::deque<Item> batch;
  while (true) {
    uint64_t flush_generation = 0;
    bool stopping = false;
    {
      std::unique_lock<std::mutex> lock(mu_);
      wake_.wait_until(lock, next_chunk_flush,
                       [&] { return !queue_.empty() || stopping_ || flush_requested_ > flush_done_; });
      batch.swap(queue_);
      queued_bytes_ = 0;
      flush_generation = flush_requested_;
      stopping = stopping_;
    }
    for (const Item& item : batch) Write(item);
    batch.clear();

    absl::Status flush_status;
    if (flush_generation > flush_done_ && writer_ != nullptr) {
      flush_status = writer_->Checkpoint();
      if (!flush_status.ok()) NoteError(flush_status);
      UpdateBytes();
    }
    if (std::chrono::steady_clock::now() >= next_chunk_flush) {
      if (writer_ != nullptr) {
        if (absl::Status s = writer_->FlushChunk(); !s.ok()) NoteError(s);
      }
      next_chunk_flush = std::chrono::steady_clock::now() + period;
    }
    if (stopping) {
      FinishFile();
      std::lock_guard<std::mutex> lock(mu_);
      flush_done_ = flush_requested_;
      flush_status_ = first_error_;
      flushed_.notify_all();
      return;
    }
    if (flush_generation > flush_done_) {
      std::lock_guard<std::mutex> lock(mu_);
      flush_done_ = flush_generation;
      flush_status_ = flush_status.ok() ? last_error_ : flush_status;
      flushed_.notify_all();
    }
  }
}

absl::Status Recorder::OpenNextFile() {
  const std::string path =
      (fs::path(options_.directory) / absl::StrFormat("%s-%04u.mcap", options_.prefix, next_index_)).string();
  ++next_index_;
  mcap::McapWriterOptions o;
  o.chunk_bytes = options_.chunk_bytes;
  o.library = "avs-recorder 1";
  o.sync = options_.sync;
  AVS_ASSIGN_OR_RETURN(writer_, mcap::McapWriter::Create(path, o));
  file_schemas_.clear();
  file_channels_.clear();
  std::lock_guard<std::mutex> lock(mu_);
  files_.push_back(path);
  return absl::OkStatus();
}

void Recorder::Write(const Item& item) {
  if (writer_ == nullptr) {
    if (std::chrono::steady_clock::now() < retry_after_) {
      dropped_write_error_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    if (absl::Status s = OpenNextFile(); !s.ok()) {
      NoteError(s);
      retry_after_ = std::chrono::steady_clock::now() + kRetryPeriod;
      dropped_write_error_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
  }
  const ChannelKey key{item.topic, item.descriptor};
  absl::Status status = [&]() -> absl::Status {
    auto channel = file_channels_.find(key);
    if (channel == file_channels_.end()) {
      auto schema = file_schemas_.find(item.descriptor);
      if (schema == file_schemas_.end()) {
        auto data = schema_data_.find(item.descriptor);
        if (data == schema_data_.end()) {
          data = schema_data_.emplace(item.descriptor, mcap::FileDescriptorSetFor(item.descriptor)).first;
        }
        AVS_ASSIGN_OR_RETURN(const uint16_t id, writer_->AddSchema(item.descriptor->full_name(),
                                                                   std::string(mcap::kProtobufEncoding), data->second));
        schema = file_schemas_.emplace(item.descriptor, id).first;
      }
      AVS_ASSIGN_OR_RETURN(const uint16_t id,
                           writer_->AddChannel(item.topic, std::string(mcap::kProtobufEncoding), schema->second));
      channel = file_channels_.emplace(key, id).first;
    }
    uint32_t& sequence = sequences_[key];
    AVS_RETURN_IF_ERROR(
        writer_->WriteMessage(channel->second, sequence, item.log_time_ns, item.log_time_ns, item.data));
    ++sequence;
    return absl::OkStatus();
  }();
  if (!status.ok()) {
    // Give up on this file (it keeps what it has: it is recoverable); a new one
    // is tried after kRetryPeriod.
    NoteError(status);
    dropped_write_error_.fetch_add(1, std::memory_order_relaxed);
    const std::string path = writer_->path();
    writer_.reset();
    finished_bytes_ += FileSize(path);
    retry_after_ = std::chrono::steady_clock::now() + kRetryPeriod;
    UpdateBytes();
    return;
  }
  recorded_.fetch_add(1, std::memory_order_relaxed);
  if (writer_->data_bytes() >= options_.max_bytes) {
    FinishFile();
  } else {
    UpdateBytes();
  }
}

void Recorder::FinishFile() {
  if (writer_ == nullptr) return;
  const uint64_t dropped = dropped_queue_full_.load() + dropped_write_error_.load();
  absl::Status s =
      writer_->AddMetadata("avs.recorder", {{"messages_in_file", absl::StrCat(writer_->message_count())},
                                            {"dropped_since_previous_file", absl::StrCat(dropped - dropped_reported_)},
                                            {"dropped_total", absl::StrCat(dropped)},
                                            {"recorded_total", absl::StrCat(recorded_.load())}});
  dropped_reported_ = dropped;
  const absl::Status closed = writer_->Close();
  if (s.ok()) s = closed;
  if (!s.ok()) NoteError(s);
  finished_bytes_ += FileSize(writer_->path());
  writer_.reset();
  UpdateBytes();
}

}  // namespace avs::onboard::recorder
