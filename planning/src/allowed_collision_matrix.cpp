#include "robosched/planning/allowed_collision_matrix.hpp"

#include <algorithm>
#include <stdexcept>

namespace robosched::planning {

int AllowedCollisionMatrix::Add(const std::string& name) {
  if (name.empty()) throw std::invalid_argument("allowed-collision entry: empty body name");
  if (const auto it = index_.find(name); it != index_.end()) return it->second;
  const std::size_t n = names_.size();
  std::vector<std::uint8_t> bits((n + 1) * (n + 1), 0);
  for (std::size_t a = 0; a < n; ++a) {
    std::copy_n(bits_.begin() + static_cast<std::ptrdiff_t>(a * n), n,
                bits.begin() + static_cast<std::ptrdiff_t>(a * (n + 1)));
  }
  bits_ = std::move(bits);
  names_.push_back(name);
  index_.emplace(name, static_cast<int>(n));
  return static_cast<int>(n);
}

int AllowedCollisionMatrix::Find(const std::string& name) const {
  const auto it = index_.find(name);
  return it == index_.end() ? -1 : it->second;
}

const std::string& AllowedCollisionMatrix::name(int index) const {
  if (index < 0 || index >= size()) {
    throw std::out_of_range("allowed-collision entry " + std::to_string(index) + " out of range (" +
                            std::to_string(size()) + " entries)");
  }
  return names_[static_cast<std::size_t>(index)];
}

void AllowedCollisionMatrix::Set(int a, int b, std::uint8_t bit, bool on) {
  if (a < 0 || b < 0 || a >= size() || b >= size()) {
    throw std::out_of_range("allowed-collision pair (" + std::to_string(a) + ", " +
                            std::to_string(b) + ") out of range (" + std::to_string(size()) +
                            " entries)");
  }
  if (a == b) {
    throw std::invalid_argument("allowed-collision pair of '" +
                                names_[static_cast<std::size_t>(a)] + "' with itself");
  }
  for (const std::size_t cell : {Cell(a, b), Cell(b, a)}) {
    bits_[cell] = static_cast<std::uint8_t>(on ? bits_[cell] | bit : bits_[cell] & ~bit);
  }
}

void AllowedCollisionMatrix::Allow(const std::string& a, const std::string& b) {
  if (a == b) throw std::invalid_argument("allowed-collision pair of '" + a + "' with itself");
  const int ia = Add(a);
  Allow(ia, Add(b));
}

void AllowedCollisionMatrix::Allow(int a, int b) { Set(a, b, kExplicit, true); }

void AllowedCollisionMatrix::Disallow(const std::string& a, const std::string& b) {
  const int ia = Find(a), ib = Find(b);
  if (ia >= 0 && ib >= 0 && ia != ib) Disallow(ia, ib);
}

void AllowedCollisionMatrix::Disallow(int a, int b) { Set(a, b, kExplicit, false); }

void AllowedCollisionMatrix::SetDefault(int a, int b, bool allowed) {
  Set(a, b, kDefault, allowed);
}

void AllowedCollisionMatrix::ClearDefaults(int a) {
  for (int b = 0; b < size(); ++b) {
    if (b != a) Set(a, b, kDefault, false);
  }
}

bool AllowedCollisionMatrix::IsAllowed(const std::string& a, const std::string& b) const {
  return IsAllowed(Find(a), Find(b));
}

bool AllowedCollisionMatrix::IsExplicitlyAllowed(int a, int b) const {
  return IsAllowed(a, b) && (bits_[Cell(a, b)] & kExplicit) != 0;
}

std::vector<std::pair<std::string, std::string>> AllowedCollisionMatrix::Pairs(
    std::uint8_t mask) const {
  std::vector<std::pair<std::string, std::string>> out;
  for (int a = 0; a < size(); ++a) {
    for (int b = a + 1; b < size(); ++b) {
      if ((bits_[Cell(a, b)] & mask) == 0) continue;
      const std::string& na = names_[static_cast<std::size_t>(a)];
      const std::string& nb = names_[static_cast<std::size_t>(b)];
      out.emplace_back(std::min(na, nb), std::max(na, nb));
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::pair<std::string, std::string>> AllowedCollisionMatrix::AllowedPairs() const {
  return Pairs(kDefault | kExplicit);
}

std::vector<std::pair<std::string, std::string>> AllowedCollisionMatrix::ExplicitPairs() const {
  return Pairs(kExplicit);
}

}  // namespace robosched::planning
