#pragma once
/// \file
/// Snapshot: a sequence lock through which one writer (the control loop) publishes a
/// value that any number of reader threads (console `status`) copy consistently.
#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace exo {

/// Latest published value of a trivially copyable T.
///
/// The value lives in an array of atomic 64-bit words, so no byte is ever accessed
/// non-atomically and ThreadSanitizer sees no race. The writer makes the sequence
/// odd, stores the words, and makes it even again; a reader copies the words
/// between two reads of the sequence and retries until both are the same even
/// number. Ordering uses release stores of the words and acquire loads of them
/// rather than relaxed accesses between standalone fences: on x86-64 this compiles
/// to the same plain moves, and unlike fences ThreadSanitizer models it.
template <class T>
class Snapshot {
  static_assert(std::is_trivially_copyable_v<T>, "Snapshot copies values as bytes");
  static_assert(std::is_default_constructible_v<T>, "Snapshot::read builds a T");

 public:
  /// Holds a value-initialised T; version() is 0. Not real-time.
  Snapshot() noexcept {
    const std::array<uint64_t, kWords> local = to_words(T{});
    for (size_t i = 0; i < kWords; ++i) {
      words_[i].store(local[i], std::memory_order_relaxed);
    }
  }

  Snapshot(const Snapshot&) = delete;
  Snapshot& operator=(const Snapshot&) = delete;

  /// Writer only (one thread). Never waits. Real-time safe.
  void publish(const T& value) noexcept {
    // Word by word straight from the value (no whole copy first: the loop publishes
    // every tick); the last word is padded with zeros.
    const auto* bytes = reinterpret_cast<const unsigned char*>(&value);
    const uint64_t sequence = sequence_.load(std::memory_order_relaxed);
    sequence_.store(sequence + 1, std::memory_order_relaxed);
    constexpr size_t kFullWords = sizeof(T) / sizeof(uint64_t);
    for (size_t i = 0; i < kFullWords; ++i) {
      uint64_t word;
      std::memcpy(&word, bytes + i * sizeof(uint64_t), sizeof word);
      words_[i].store(word, std::memory_order_release);
    }
    if constexpr (kFullWords < kWords) {
      uint64_t word = 0;
      std::memcpy(&word, bytes + kFullWords * sizeof(uint64_t), sizeof(T) - kFullWords * sizeof(uint64_t));
      words_[kFullWords].store(word, std::memory_order_release);
    }
    sequence_.store(sequence + 2, std::memory_order_release);
  }

  /// Any thread. The last value published (a value-initialised T before the first
  /// publish()); retries while a publish() is in progress. Not real-time: it may
  /// spin for as long as the writer keeps overlapping it.
  T read() const noexcept {
    std::array<uint64_t, kWords> local{};
    for (;;) {
      const uint64_t before = sequence_.load(std::memory_order_acquire);
      if (before % 2 != 0) {
        continue;
      }
      for (size_t i = 0; i < kWords; ++i) {
        local[i] = words_[i].load(std::memory_order_acquire);
      }
      if (sequence_.load(std::memory_order_relaxed) == before) {
        break;
      }
    }
    T value;
    std::memcpy(&value, reinterpret_cast<const unsigned char*>(local.data()), sizeof(T));
    return value;
  }

  /// Any thread. Number of completed publish() calls. Real-time safe.
  uint64_t version() const noexcept { return sequence_.load(std::memory_order_acquire) / 2; }

 private:
  static constexpr size_t kWords = (sizeof(T) + sizeof(uint64_t) - 1) / sizeof(uint64_t);

  static std::array<uint64_t, kWords> to_words(const T& value) noexcept {
    std::array<uint64_t, kWords> words{};
    std::memcpy(words.data(), &value, sizeof(T));
    return words;
  }

  std::atomic<uint64_t> sequence_{0};
  std::array<std::atomic<uint64_t>, kWords> words_{};
};

}  // namespace exo
