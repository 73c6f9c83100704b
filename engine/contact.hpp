#pragma once
// One active contact of the last force evaluation, as seen by stress sums,
// energy budgets, rendering and export.
#include <cstdint>
#include <cstddef>
#include <memory>
#include <stdexcept>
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

// World::contacts: the records of the last force evaluation, when it wrote them. A step writes them
// only when asked (World::contacts_wanted): they are a sixth of a disk step's time and most steps
// have no reader. Reading the records of a step that did not write them throws std::logic_error
// instead of giving another step's contacts. collide writes through buffer().
class ContactRecords {
 public:
  using value_type = Contact;
  using iterator = ContactList::iterator;
  using const_iterator = ContactList::const_iterator;

  const_iterator begin() const { return checked().begin(); }
  const_iterator end() const { return checked().end(); }
  iterator begin() { return checked_mut().begin(); }
  iterator end() { return checked_mut().end(); }
  std::size_t size() const { return checked().size(); }
  bool empty() const { return checked().empty(); }
  const Contact& operator[](std::size_t k) const { return checked()[k]; }
  Contact& operator[](std::size_t k) { return checked_mut()[k]; }
  // No contacts (and current: an empty state has none to miss).
  void clear() {
    list_.clear();
    current_ = true;
  }
  const ContactList& list() const { return checked(); }
  // Whether the last force evaluation wrote the records.
  bool current() const { return current_; }

  // For the force evaluation (collide.cpp): the buffer, and whether it now holds this step's records.
  ContactList& buffer() { return list_; }
  void set_current(bool current) { current_ = current; }

 private:
  const ContactList& checked() const {
    if (!current_)
      throw std::logic_error(
          "world.contacts read after a step that did not record them: set World::contacts_wanted before the step "
          "whose contacts are read");
    return list_;
  }
  ContactList& checked_mut() {
    checked();
    return list_;
  }
  ContactList list_;
  bool current_ = true;
};

}  // namespace granbend
