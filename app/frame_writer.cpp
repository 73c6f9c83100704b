#include "frame_writer.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

#include "engine/rve.hpp"
#include "engine/stiffness.hpp"
#include "render/frames.hpp"
#include "render/increment_field.hpp"
#include "render/snapshot.hpp"
#include "render/vtk_export.hpp"

namespace granbend {

namespace {

render::SceneOptions scene_options(const FrameSettings& f) {
  render::SceneOptions o;
  using C = render::ParticleColouring;
  o.colour_by = f.colour_by == "rotation"       ? C::Rotation
                : f.colour_by == "displacement" ? C::Displacement
                : f.colour_by == "coordination" ? C::Coordination
                : f.colour_by == "friction"     ? C::MobilisedFriction
                                                : C::Role;
  o.force_chains = f.force_chains;
  o.rotation = f.rotation;
  o.rve_through_centres = f.rve_through_centers;
  o.rve_encompassing = f.rve_encompassing;
  o.flexible_chain = f.boundary_chain;
  o.periodic_cell = f.periodic_cell;
  o.orientation = f.orientation;
  o.increment_field = f.increment_field;
  o.text = f.text;
  return o;
}

struct FrameState {
  std::unique_ptr<render::FrameRenderer> renderer;  // made at the first frame
  std::map<std::uint64_t, int> count;               // frames so far, per seed
  std::map<std::uint64_t, std::unique_ptr<render::VtkSeries>> series;  // one .pvd series per member
};

}  // namespace

FrameSink make_png_frame_sink(const Preset& preset, const std::string& out_dir) {
  const std::filesystem::path dir = std::filesystem::path(out_dir) / "frames";
  const std::filesystem::path vtk_dir = std::filesystem::path(out_dir) / "vtk";
  if (preset.frames.enabled) std::filesystem::create_directories(dir);
  if (preset.frames.vtk) std::filesystem::create_directories(vtk_dir);
  auto state = std::make_shared<FrameState>();
  const FrameSettings settings = preset.frames;
  const render::SceneOptions options = scene_options(settings);
  const std::string name = preset.name;
  return [state, settings, options, name, dir, vtk_dir](const FrameRequest& r) {
    if (settings.enabled && !state->renderer)
      state->renderer = std::make_unique<render::FrameRenderer>(settings.width, settings.height);
    render::SnapshotText text{name, r.stage, std::nullopt, std::nullopt};
    if (r.strain >= 0.0) text.strain = r.strain;
    render::Snapshot snap =
        render::make_snapshot(r.world, r.boundary, r.rve, r.reference, text,
                              render::outline_points_per_radian_for(r.world, std::min(settings.width, settings.height)));
    // A probe's frames carry its start: the increment since then is the field to draw. The
    // stability mode needs the flexible boundary (its membrane and sides enter the matrix).
    if (options.increment_field && settings.increment_source == "stability_mode") {
      if (r.boundary != nullptr) snap.increment = render::increment_of_mode(smallest_stability_mode(r.world, *r.boundary));
    } else if (options.increment_field && r.reference != nullptr) {
      snap.increment = render::increment_between(*r.reference, snapshot_configuration(r.world), render::kProbeIncrementLabel,
                                                 &r.world.cell);
    }
    const int k = state->count[r.seed]++;
    if (settings.vtk) {
      auto& series = state->series[r.seed];
      if (!series) series = std::make_unique<render::VtkSeries>(vtk_dir, "seed" + std::to_string(r.seed));
      series->add(snap, static_cast<double>(k));  // frame index as the ParaView time (stages differ in time units)
    }
    if (!settings.enabled) return;
    char file[128];
    std::snprintf(file, sizeof file, "seed%llu_%04d_%s.png", static_cast<unsigned long long>(r.seed), k,
                  r.stage.c_str());
    state->renderer->write_png(snap, options, dir / file);
  };
}

}  // namespace granbend
