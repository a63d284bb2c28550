#pragma once
/// \file
/// A telemetry sink that keeps what it receives, for tests that read a stream back.
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "src/telemetry/sink.hpp"

namespace exo::test {

/// What a capturing sink received; shared so that it outlives the sink.
struct Captured {
  std::mutex mutex;
  std::string bytes;

  std::string text() {
    std::lock_guard<std::mutex> lock(mutex);
    return bytes;
  }
  /// Every record, parsed.
  std::vector<nlohmann::json> records() {
    std::vector<nlohmann::json> parsed;
    std::istringstream lines(text());
    for (std::string line; std::getline(lines, line);) parsed.push_back(nlohmann::json::parse(line));
    return parsed;
  }
  /// The event records, parsed.
  std::vector<nlohmann::json> events() {
    std::vector<nlohmann::json> parsed;
    for (nlohmann::json& record : records())
      if (record["type"] == "event") parsed.push_back(std::move(record));
    return parsed;
  }
};

class CaptureSink final : public Sink {
 public:
  explicit CaptureSink(std::shared_ptr<Captured> captured) : captured_(std::move(captured)) {}
  Status write(std::string_view bytes) override {
    std::lock_guard<std::mutex> lock(captured_->mutex);
    captured_->bytes.append(bytes);
    return Status::Ok();
  }
  Status flush() override { return Status::Ok(); }
  std::string describe() const override { return "capture"; }

 private:
  std::shared_ptr<Captured> captured_;
};

}  // namespace exo::test
