// scene_layers_bench: the cost of render::Scene::update with overlays on and off (issue 6:
// "no overlay geometry for overlays that are off"; render/scene.hpp: a layer that is off is not
// built). No GL context is made: update() only builds or rewrites VTK geometry.
//
//   BM_SceneUpdate/<case>   in-place update (the topology kept, every point rewritten) of a
//                           1024-circle flexible-boundary state with its RVE and a reference
//                           configuration; case 0: every overlay on; 1..8: all on but one
//                           (rotation, orientation, force chains, flexible chain, periodic cell,
//                           RVE encompassing, RVE through centres, text); 9: particles only;
//                           10: everything off.
//   BM_SceneBuild/<case>    the same, built from scratch (a new Scene each time)
//   BM_Snapshot             make_snapshot of that state (paid once per frame, whatever the layers)
#include <benchmark/benchmark.h>

#include <iostream>

#include "bench/dense_packings.hpp"
#include "engine/flexible_boundary.hpp"
#include "engine/probe.hpp"
#include "engine/rve.hpp"
#include "render/scene.hpp"
#include "render/snapshot.hpp"

using namespace granbend;
namespace gr = granbend::render;

namespace {

struct Prepared {
  World world;
  FlexibleBoundary boundary;
  Rve rve;
  Configuration reference;
  gr::Snapshot a, b;  // b: a moved by 1e-4 (same topology: the in-place path)
};

const Prepared& prepared() {
  static Prepared* p = [] {
    auto* s = new Prepared;
    s->world = bench::dense_packing(ShapeKind::Circle, 1024, WorldParams{}, &std::cerr);
    run(s->world, 1);
    s->boundary = convert_to_flexible(s->world, 1e-3);
    RelaxCriterion c;
    c.force_ratio = c.moment_ratio = 1e-4;
    relax_flexible(s->world, s->boundary, c);
    s->rve = define_rve(s->world, s->boundary);
    s->reference = snapshot_configuration(s->world);
    // A bending-like rotation field so the rotation layer has something to show.
    for (std::size_t k = 0; k < s->reference.theta.size(); ++k) s->reference.theta[k] -= 1e-3 * s->world.particles.x[k];
    s->a = gr::make_snapshot(s->world, &s->boundary, &s->rve, &s->reference, {"bench", "bending", 0.01, {}});
    s->b = s->a;
    const Vec2 d(1e-4, 0.0);
    for (auto& q : s->b.particles) q.position += d;
    for (auto& q : s->b.outline_points) q += d;
    for (auto& c2 : s->b.contacts) {
      c2.a += d;
      c2.b += d;
      c2.point += d;
    }
    return s;
  }();
  return *p;
}

gr::SceneOptions options_for(int which) {
  gr::SceneOptions o;
  o.rotation = true;
  o.orientation = true;
  if (which == 9 || which == 10) {
    o.rotation = o.orientation = o.force_chains = o.flexible_chain = o.periodic_cell = o.rve_encompassing =
        o.rve_through_centres = o.text = o.keys = false;
    o.particles = which == 9;
    return o;
  }
  switch (which) {
    case 1: o.rotation = false; break;
    case 2: o.orientation = false; break;
    case 3: o.force_chains = false; break;
    case 4: o.flexible_chain = false; break;
    case 5: o.periodic_cell = false; break;
    case 6: o.rve_encompassing = false; break;
    case 7: o.rve_through_centres = false; break;
    case 8: o.text = false; break;
    default: break;
  }
  return o;
}

const char* case_name(int which) {
  static const char* names[] = {"all on",          "rotation off",    "orientation off",   "force chains off",
                                "flexible chain off", "periodic cell off", "RVE encompassing off", "RVE centres off",
                                "text off",        "particles only",  "everything off"};
  return names[which];
}

void BM_SceneUpdate(benchmark::State& state) {
  const Prepared& p = prepared();
  const gr::SceneOptions o = options_for(static_cast<int>(state.range(0)));
  gr::Scene scene;
  scene.set_viewport_size(1024, 1024);
  scene.update(p.a, o);
  bool flip = false;
  for (auto _ : state) {
    scene.update(flip ? p.a : p.b, o);
    flip = !flip;
  }
  state.SetLabel(case_name(static_cast<int>(state.range(0))));
  state.counters["layers_built"] = static_cast<double>(scene.built_layers().size());
  int rebuilds = 0;
  for (gr::Layer l : scene.built_layers()) rebuilds += scene.stats(l).builds;
  state.counters["layer_builds"] = rebuilds;  // one per built layer: the loop updated in place
}
BENCHMARK(BM_SceneUpdate)->DenseRange(0, 10)->Unit(benchmark::kMillisecond);

void BM_SceneBuild(benchmark::State& state) {
  const Prepared& p = prepared();
  const gr::SceneOptions o = options_for(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    gr::Scene scene;
    scene.set_viewport_size(1024, 1024);
    scene.update(p.a, o);
  }
  state.SetLabel(case_name(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_SceneBuild)->Arg(0)->Arg(3)->Arg(9)->Arg(10)->Unit(benchmark::kMillisecond);

void BM_Snapshot(benchmark::State& state) {
  const Prepared& p = prepared();
  for (auto _ : state)
    benchmark::DoNotOptimize(gr::make_snapshot(p.world, &p.boundary, &p.rve, &p.reference, {"bench", "bending", 0.01, {}}));
}
BENCHMARK(BM_Snapshot)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
