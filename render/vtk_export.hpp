// VTK XML files of a Snapshot for ParaView: particles, contacts and boundaries as .vtp poly data
// (vtkXMLPolyDataWriter, appended binary, zlib), and .pvd collections for time series (written by
// hand). Role and shape codes are the integer values of render::Role and engine ShapeKind; their
// names are in each file's field data ("role_names", "shape_names").
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "render/snapshot.hpp"

namespace granbend::render {

/// One polygon per particle (its outline), cell data: id, shape (kind code), template, size,
/// angle, rotation, displacement, velocity (3 components, z = 0), spin, role (code),
/// coordination, mobilised_friction; with Snapshot::increment also increment_displacement (3
/// components) and increment_rotation, its label in the field data ("increment_label").
void write_particles_vtp(const Snapshot& snapshot, const std::filesystem::path& path);

/// One line per contact, centre of i to centre of j's image (through the contact point for
/// non-convex pairs), cell data: i, j, fn, ft, normal_force and tangential_force (vectors on j),
/// force (their sum), point (the contact point), sliding, wrapped.
void write_contacts_vtp(const Snapshot& snapshot, const std::filesystem::path& path);

/// Closed polylines, cell data "boundary": 0 flexible chain, 1 RVE through centres, 2 RVE
/// encompassing, 3 periodic cell (only those the snapshot has).
void write_boundaries_vtp(const Snapshot& snapshot, const std::filesystem::path& path);

struct VtkFiles {
  std::filesystem::path particles, contacts, boundaries;
};

/// The three files `<stem>_particles.vtp`, `<stem>_contacts.vtp`, `<stem>_boundaries.vtp` in
/// `directory` (created if missing).
VtkFiles write_vtk(const Snapshot& snapshot, const std::filesystem::path& directory, const std::string& stem);

struct PvdEntry {
  double time = 0.0;
  std::filesystem::path file;  ///< written relative to the .pvd's directory when inside it
  int part = 0;
};

/// A ParaView collection file listing `entries` (written to a temporary file, then renamed).
void write_pvd(const std::filesystem::path& pvd, std::span<const PvdEntry> entries);

/// A time series in `directory`: add() writes `<stem>_<kind>_<index>.vtp` (kind = particles,
/// contacts, boundaries; index zero-padded to 6 digits) and rewrites `<stem>_particles.pvd`,
/// `<stem>_contacts.pvd` and `<stem>_boundaries.pvd`, so that the series is readable after every
/// frame.
class VtkSeries {
 public:
  VtkSeries(std::filesystem::path directory, std::string stem);
  VtkFiles add(const Snapshot& snapshot, double time);
  std::size_t size() const noexcept { return particles_.size(); }
  std::filesystem::path pvd(const std::string& kind) const;  // "particles", "contacts", "boundaries"

 private:
  std::filesystem::path directory_;
  std::string stem_;
  std::vector<PvdEntry> particles_, contacts_, boundaries_;
};

}  // namespace granbend::render
