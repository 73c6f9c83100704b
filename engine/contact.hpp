#pragma once
// One active contact of the last force evaluation, as seen by stress sums,
// energy budgets, rendering and export.
#include <cstdint>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include "vec2.hpp"

namespace granbend {

// Plain data (no initialisers): the narrow phase writes thousands per step.
struct Contact {
  std::uint32_t i, j;           // particles, i < j
  std::int8_t shift_x, shift_y; // j's periodic image
  std::int16_t group_i, group_j;
  Vec2 point;    // contact point, in i's frame of images
  Vec2 normal;   // unit, from i towards j
  Vec2 branch;   // x_j(image) - x_i
  double overlap;
  double fn;     // normal force magnitude (>= 0), on j along +normal
  double ft;     // tangential force on j along perp(normal)
  bool sliding;  // at the Coulomb limit
  // Force exerted on j by i (the force on i is its negative).
  Vec2 force_on_j() const { return fn * normal + ft * perp(normal); }
};

// An allocator whose value-less construct leaves a trivial element uninitialised: collide sizes
// the contact list to its capacity before every force evaluation and fills the entries it uses,
// and std::allocator's value-initialisation had zeroed the rest of the buffer at every step.
template <class T, class A = std::allocator<T>>
struct DefaultInitAllocator : A {
  using A::A;
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U, typename std::allocator_traits<A>::template rebind_alloc<U>>;
  };
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    std::allocator_traits<A>::construct(static_cast<A&>(*this), p, std::forward<Args>(args)...);
  }
};

// The contacts of a force evaluation (World::contacts): every field of an entry is written by the
// narrow phase (collide.cpp, apply_contact).
using ContactList = std::vector<Contact, DefaultInitAllocator<Contact>>;

}  // namespace granbend
