// Open-addressing hash map from 64-bit keys to 32-bit values (DESIGN §6: cells are hashed by 64-bit
// keys in open-addressing tables). Never iterated into output: callers keep their own ordered lists.
#pragma once
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace ivmesh {

class HashMap64 {
 public:
  static constexpr uint64_t kEmpty = ~uint64_t(0);
  explicit HashMap64(size_t expected = 16) { rehash(expected * 2 + 16); }

  // Value for key, or `missing` when absent.
  uint32_t find(uint64_t key, uint32_t missing = ~0u) const {
    size_t i = slot(key);
    while (true) {
      if (keys_[i] == key) return vals_[i];
      if (keys_[i] == kEmpty) return missing;
      i = (i + 1) & mask_;
    }
  }
  bool contains(uint64_t key) const { return has_exact(key); }
  // Inserts (key, value) if absent; returns the stored value and whether it was inserted.
  std::pair<uint32_t, bool> insert(uint64_t key, uint32_t value) {
    if ((size_ + 1) * 2 > keys_.size()) rehash(keys_.size() * 2);
    size_t i = slot(key);
    while (true) {
      if (keys_[i] == key) return {vals_[i], false};
      if (keys_[i] == kEmpty) {
        keys_[i] = key;
        vals_[i] = value;
        ++size_;
        return {value, true};
      }
      i = (i + 1) & mask_;
    }
  }
  void set(uint64_t key, uint32_t value) {
    if ((size_ + 1) * 2 > keys_.size()) rehash(keys_.size() * 2);
    size_t i = slot(key);
    while (keys_[i] != key && keys_[i] != kEmpty) i = (i + 1) & mask_;
    if (keys_[i] == kEmpty) ++size_;
    keys_[i] = key;
    vals_[i] = value;
  }
  size_t size() const { return size_; }

 private:
  bool has_exact(uint64_t key) const {
    size_t i = slot(key);
    while (keys_[i] != kEmpty) {
      if (keys_[i] == key) return true;
      i = (i + 1) & mask_;
    }
    return false;
  }
  static uint64_t mix(uint64_t x) {
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ull;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebull;
    return x ^ (x >> 31);
  }
  size_t slot(uint64_t key) const { return size_t(mix(key)) & mask_; }
  void rehash(size_t want) {
    size_t cap = 16;
    while (cap < want) cap <<= 1;
    std::vector<uint64_t> old_keys = std::move(keys_);
    std::vector<uint32_t> old_vals = std::move(vals_);
    keys_.assign(cap, kEmpty);
    vals_.assign(cap, 0);
    mask_ = cap - 1;
    size_ = 0;
    for (size_t i = 0; i < old_keys.size(); ++i)
      if (old_keys[i] != kEmpty) insert(old_keys[i], old_vals[i]);
  }
  std::vector<uint64_t> keys_;
  std::vector<uint32_t> vals_;
  size_t mask_ = 0, size_ = 0;
};

}  // namespace ivmesh
