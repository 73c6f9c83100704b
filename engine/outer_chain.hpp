#pragma once
// The closed chain of a set of particles' outermost members: the outer face of
// a graph on their centres, walked counter-clockwise. The flexible boundary's
// ring is such a chain (on the proximity graph: every particle on the
// assembly's perimeter, touching or not).
#include <cstdint>
#include <vector>

#include "world.hpp"

namespace granbend {

// The particles (open space) whose bounding circles are at most `gap` apart (so every touching
// pair is joined, whatever the shapes), as an undirected adjacency list, neighbours sorted.
std::vector<std::vector<std::uint32_t>> proximity_graph(const World& world, double gap);

// CCW outer chain of the largest connected component of the members.
// Walks the outer face (exterior on the right); where the walk visits a
// particle twice (a cut vertex: dangling branches, blocks joined at one
// particle) it is split into simple cycles and the one enclosing the largest
// area is kept, so the result is a simple closed polygon of centres. Empty if
// fewer than three members are joined.
std::vector<std::uint32_t> outer_chain(const World& world, const std::vector<std::vector<std::uint32_t>>& graph,
                                       const std::vector<bool>& in_set);

}  // namespace granbend
