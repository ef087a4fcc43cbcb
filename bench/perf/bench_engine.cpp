// Engine benchmarks (Google Benchmark): rendering next to raw Embree ray loops on the very same
// Embree scene, scene build/update, scene generation and pushes. Run single-threaded; see
// bench/README.md for what each benchmark measures and scripts/bench_engine for the recorded run.
#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "laxray/engine/generator.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/engine/scene.hpp"

namespace {

using laxray::FloorCrowding;
using laxray::Frame;
using laxray::GeneratorConfig;
using laxray::Renderer;
using laxray::Scene;

constexpr uint64_t kSceneSeed = 7;  // the one scene per occluder count that the render benches use

// generator settings per occluder count: the default (target fully hidden) up to 8 occluders;
// 20 occluders do not all fit with a hidden target, so the occlusion requirement is dropped
GeneratorConfig config_for(int occluders) {
  GeneratorConfig c;
  c.occluders = occluders;
  if (occluders > 8) c.max_visible_fraction = 1.0;
  return c;
}

// one generated scene per occluder count, generated on first use and kept for the process
const Scene& scene_for(int occluders) {
  static std::map<int, std::unique_ptr<Scene>> cache;
  auto& s = cache[occluders];
  if (!s) s = std::make_unique<Scene>(laxray::generate_scene(config_for(occluders), kSceneSeed));
  return *s;
}

// the machine and library in the JSON context (benchmark_main owns main, so a static registers)
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const size_t value = line.find_first_not_of(" \t", line.find(':') + 1);
      if (line.find(':') != std::string::npos && value != std::string::npos)
        return line.substr(value);
    }
  return "unknown";
}
[[maybe_unused]] const bool kContextAdded = [] {
  benchmark::AddCustomContext("cpu_model", cpu_model());
  benchmark::AddCustomContext("embree_version", RTC_VERSION_STRING);
  benchmark::AddCustomContext("laxray_threads", "1 (the renderer is single-threaded per scene)");
  return true;
}();

void set_ftz_daz() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

// Every primary ray of the camera, precomputed outside the timed loops, in the renderer's order:
// 4x4 pixel tiles row-major, lanes row-major inside a tile (SoA per tile, 16 lanes each, 64-byte
// aligned as rtcIntersect16 requires). The directions are exactly the renderer's (double
// ray_direction rounded to float).
struct alignas(64) RayTile {
  float dir[3][16];
  int valid[16];  // -1 valid, 0 outside the image
};

struct PrimaryRays {
  int rays = 0;  // valid rays (pixels)
  float org[3] = {0, 0, 0};
  std::vector<RayTile> tiles;

  explicit PrimaryRays(const laxray::PinholeCamera& cam) {
    const laxray::Camera& k = cam.intrinsics;
    for (int a = 0; a < 3; ++a) org[a] = static_cast<float>(cam.origin[a]);
    for (int v0 = 0; v0 < k.height; v0 += 4)
      for (int u0 = 0; u0 < k.width; u0 += 4) {
        RayTile t;
        for (int l = 0; l < 16; ++l) {
          const int u = u0 + (l & 3), v = v0 + (l >> 2);
          const bool in = u < k.width && v < k.height;
          double d[3];
          cam.ray_direction(u, v, d);
          for (int a = 0; a < 3; ++a) t.dir[a][l] = static_cast<float>(d[a]);
          t.valid[l] = in ? -1 : 0;
          rays += in;
        }
        tiles.push_back(t);
      }
  }
};

// the two Embree scenes a pixel's ray meets, as the renderer traces them: the shelf's first,
// then the objects' from its hit
struct RawScenes {
  RTCScene shelf, objects;
};

// (a) raw coherent 4x4 packets: fill, rtcIntersect16 on the shelf then the objects, fold hits
// into a checksum; nothing else
uint64_t trace_packets(RawScenes scenes, const PrimaryRays& r) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  uint64_t checksum = 0;
  alignas(64) RTCRayHit16 rh;
  for (const RayTile& t : r.tiles) {
    for (int l = 0; l < 16; ++l) {
      rh.ray.org_x[l] = r.org[0];
      rh.ray.org_y[l] = r.org[1];
      rh.ray.org_z[l] = r.org[2];
      rh.ray.dir_x[l] = t.dir[0][l];
      rh.ray.dir_y[l] = t.dir[1][l];
      rh.ray.dir_z[l] = t.dir[2][l];
      rh.ray.tnear[l] = 0.0f;
      rh.ray.tfar[l] = INFINITY;
      rh.ray.mask[l] = 0xFFFFFFFF;
      rh.ray.time[l] = 0.0f;
      rh.ray.flags[l] = 0;
      rh.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(t.valid, scenes.shelf, &context, &rh);
    rtcIntersect16(t.valid, scenes.objects, &context, &rh);
    for (int l = 0; l < 16; ++l) checksum += rh.hit.geomID[l] + rh.hit.primID[l];
  }
  return checksum;
}

// (b) the same rays one at a time with rtcIntersect1
uint64_t trace_single(RawScenes scenes, const PrimaryRays& r) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  uint64_t checksum = 0;
  for (const RayTile& t : r.tiles) {
    for (int l = 0; l < 16; ++l) {
      if (!t.valid[l]) continue;
      RTCRayHit rh;
      rh.ray.org_x = r.org[0];
      rh.ray.org_y = r.org[1];
      rh.ray.org_z = r.org[2];
      rh.ray.dir_x = t.dir[0][l];
      rh.ray.dir_y = t.dir[1][l];
      rh.ray.dir_z = t.dir[2][l];
      rh.ray.tnear = 0.0f;
      rh.ray.tfar = INFINITY;
      rh.ray.mask = 0xFFFFFFFF;
      rh.ray.time = 0.0f;
      rh.ray.flags = 0;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scenes.shelf, &context, &rh);
      rtcIntersect1(scenes.objects, &context, &rh);
      checksum += rh.hit.geomID + rh.hit.primID;
    }
  }
  return checksum;
}

// rays per iteration as items/s and as a Mray/s counter
void report_rays(benchmark::State& state, int rays) {
  state.SetItemsProcessed(state.iterations() * rays);
  state.counters["Mray/s"] =
      benchmark::Counter(rays * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

// rays of r that hit anything in the scenes, traced as in trace_packets (untimed check)
int count_hits(RawScenes scenes, const PrimaryRays& r) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  int hits = 0;
  for (const RayTile& t : r.tiles)
    for (int l = 0; l < 16; ++l) {
      if (!t.valid[l]) continue;
      RTCRayHit rh;
      rh.ray.org_x = r.org[0];
      rh.ray.org_y = r.org[1];
      rh.ray.org_z = r.org[2];
      rh.ray.dir_x = t.dir[0][l];
      rh.ray.dir_y = t.dir[1][l];
      rh.ray.dir_z = t.dir[2][l];
      rh.ray.tnear = 0.0f;
      rh.ray.tfar = INFINITY;
      rh.ray.mask = 0xFFFFFFFF;
      rh.ray.time = 0.0f;
      rh.ray.flags = 0;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scenes.shelf, &context, &rh);
      rtcIntersect1(scenes.objects, &context, &rh);
      hits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
    }
  return hits;
}

// a renderer set to the scene's initial state, ready to trace; checks once that the raw rays
// see what Renderer::render sees (same scene, same rays)
struct RenderFixture {
  const Scene& scene;
  Renderer renderer;
  PrimaryRays rays;
  RawScenes raw_scenes;
  explicit RenderFixture(int occluders)
      : scene(scene_for(occluders)), renderer(scene.model), rays(renderer.camera()) {
    renderer.set_state(scene.state);
    raw_scenes = {static_cast<RTCScene>(laxray::new_embree_shelf_scene(scene.model.shelf)),
                  static_cast<RTCScene>(renderer.embree_scene())};
    Frame frame;
    renderer.render(frame);
    int rendered = 0;
    for (float d : frame.depth) rendered += d > 0;
    const int raw = count_hits(raw_scenes, rays);
    if (rendered != raw) {
      std::fprintf(stderr, "bench_engine: render hits %d pixels, raw rays hit %d\n", rendered, raw);
      std::abort();
    }
  }
  ~RenderFixture() { rtcReleaseScene(raw_scenes.shelf); }
  RenderFixture(const RenderFixture&) = delete;
  RenderFixture& operator=(const RenderFixture&) = delete;
};

// Renderer::render: depth + segmentation of the whole 256x256 image
void BM_Render(benchmark::State& state) {
  RenderFixture f(static_cast<int>(state.range(0)));
  Frame frame;
  for (auto _ : state) {
    f.renderer.render(frame);
    benchmark::DoNotOptimize(frame.depth.data());
    benchmark::ClobberMemory();
  }
  report_rays(state, f.rays.rays);
}
BENCHMARK(BM_Render)->ArgName("occluders")->Arg(2)->Arg(8)->Arg(20)->Unit(benchmark::kMicrosecond);

// Renderer::render with the Lambert shade image as well (colour observations)
void BM_RenderShade(benchmark::State& state) {
  RenderFixture f(static_cast<int>(state.range(0)));
  Frame frame;
  for (auto _ : state) {
    f.renderer.render(frame, true);
    benchmark::DoNotOptimize(frame.shade.data());
    benchmark::ClobberMemory();
  }
  report_rays(state, f.rays.rays);
}
BENCHMARK(BM_RenderShade)->ArgName("occluders")->Arg(8)->Unit(benchmark::kMicrosecond);

// (a) raw rtcIntersect16 coherent 4x4 packets on the renderer's own Embree scene
void BM_RawPackets16(benchmark::State& state) {
  RenderFixture f(static_cast<int>(state.range(0)));
  const RawScenes scene = f.raw_scenes;
  set_ftz_daz();
  for (auto _ : state) benchmark::DoNotOptimize(trace_packets(scene, f.rays));
  report_rays(state, f.rays.rays);
}
BENCHMARK(BM_RawPackets16)
    ->ArgName("occluders")
    ->Arg(2)
    ->Arg(8)
    ->Arg(20)
    ->Unit(benchmark::kMicrosecond);

// (b) raw rtcIntersect1, one ray at a time, same scene and rays
void BM_RawSingle1(benchmark::State& state) {
  RenderFixture f(static_cast<int>(state.range(0)));
  const RawScenes scene = f.raw_scenes;
  set_ftz_daz();
  for (auto _ : state) benchmark::DoNotOptimize(trace_single(scene, f.rays));
  report_rays(state, f.rays.rays);
}
BENCHMARK(BM_RawSingle1)
    ->ArgName("occluders")
    ->Arg(2)
    ->Arg(8)
    ->Arg(20)
    ->Unit(benchmark::kMillisecond);

// this thread's CPU time in seconds (immune to time the scheduler gives other processes)
double thread_cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// render and raw packets interleaved in every iteration, so that machine noise hits both alike;
// each half is timed in thread CPU time. Counters: ratio = raw packet time / render time
// (= render throughput / raw packet throughput), and both throughputs in Mray/s
void BM_RenderVsRawPackets(benchmark::State& state) {
  RenderFixture f(static_cast<int>(state.range(0)));
  const RawScenes scene = f.raw_scenes;
  Frame frame;
  double t_render = 0, t_raw = 0;
  for (auto _ : state) {
    const double t0 = thread_cpu_seconds();
    f.renderer.render(frame);
    benchmark::DoNotOptimize(frame.depth.data());
    benchmark::ClobberMemory();
    const double t1 = thread_cpu_seconds();
    benchmark::DoNotOptimize(trace_packets(scene, f.rays));
    const double t2 = thread_cpu_seconds();
    t_render += t1 - t0;
    t_raw += t2 - t1;
  }
  const double n = static_cast<double>(state.iterations()) * f.rays.rays;
  state.counters["ratio"] = t_render > 0 ? t_raw / t_render : 0;
  state.counters["render_Mray/s"] = t_render > 0 ? n / t_render * 1e-6 : 0;
  state.counters["raw_Mray/s"] = t_raw > 0 ? n / t_raw * 1e-6 : 0;
}
BENCHMARK(BM_RenderVsRawPackets)
    ->ArgName("occluders")
    ->Arg(2)
    ->Arg(8)
    ->Arg(20)
    ->Unit(benchmark::kMicrosecond);

// Renderer::set_state: vertex rewrite + geometry and scene commit, alternating between two
// different states so every call really moves the objects
void BM_SetState(benchmark::State& state) {
  const Scene& s = scene_for(static_cast<int>(state.range(0)));
  Renderer renderer(s.model);
  laxray::SceneState moved = s.state;
  for (double& x : moved.x) x += 0.002;
  const laxray::SceneState* states[2] = {&s.state, &moved};
  size_t i = 0;
  for (auto _ : state) renderer.set_state(*states[i++ & 1]);
}
BENCHMARK(BM_SetState)->ArgName("occluders")->Arg(8)->Unit(benchmark::kMicrosecond);

// Renderer construction (shelf mesh, merged object mesh, Embree scene) and destruction
void BM_RendererConstruct(benchmark::State& state) {
  const Scene& s = scene_for(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    Renderer renderer(s.model);
    benchmark::DoNotOptimize(renderer.embree_scene());
  }
}
BENCHMARK(BM_RendererConstruct)->ArgName("occluders")->Arg(8)->Unit(benchmark::kMicrosecond);

// construction plus the first set_state (first full BVH build): the cost of a fresh scene
void BM_RendererConstructSetState(benchmark::State& state) {
  const Scene& s = scene_for(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    Renderer renderer(s.model);
    renderer.set_state(s.state);
    benchmark::DoNotOptimize(renderer.embree_scene());
  }
}
BENCHMARK(BM_RendererConstructSetState)
    ->ArgName("occluders")
    ->Arg(8)
    ->Unit(benchmark::kMicrosecond);

// generate_scene with the default config (target fully hidden), a new seed every iteration:
// the mean over seeds 1, 2, 3, ... of the whole rejection-sampling generation, renders included
void BM_GenerateScene(benchmark::State& state) {
  const GeneratorConfig c = config_for(static_cast<int>(state.range(0)));
  uint64_t seed = 1;
  for (auto _ : state) {
    Scene s = laxray::generate_scene(c, seed++);
    benchmark::DoNotOptimize(s.state.x.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GenerateScene)
    ->ArgName("occluders")
    ->Arg(2)
    ->Arg(4)
    ->Arg(6)
    ->Arg(8)
    ->Unit(benchmark::kMillisecond);

// generate_scene for the stacked family (its defaults, target fully hidden from the stacked
// camera), a new seed every iteration; the counters are the scenes' mean crowding
// (floor_crowding): floor fill, lateral room in the target's row and in front of it (m), the
// share of scenes whose tightest slice in front of the target has less room than the target's
// width, and the stacks' height in objects
void BM_GenerateStackedScene(benchmark::State& state) {
  GeneratorConfig c;
  c.occluders = static_cast<int>(state.range(0));
  c.stacked = true;
  uint64_t seed = 1;
  double fill = 0, row = 0, front_min = 0, front_mean = 0, levels = 0, tight = 0;
  for (auto _ : state) {
    Scene s = laxray::generate_scene(c, seed++);
    benchmark::DoNotOptimize(s.state.x.data());
    const FloorCrowding f = laxray::floor_crowding(s);
    fill += f.floor_fill;
    row += f.target_row_room;
    front_min += f.front_room_min;
    front_mean += f.front_room_mean;
    levels += f.max_level + 1;
    // the tightest slice in front of the target has less room than the target is wide
    tight += f.front_room_min < laxray::target_for_aspect_ratio(c.target_aspect_ratio).width;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["floor_fill"] = fill / n;
  state.counters["row_room_m"] = row / n;
  state.counters["front_room_min_m"] = front_min / n;
  state.counters["front_room_mean_m"] = front_mean / n;
  state.counters["stack_levels"] = levels / n;
  state.counters["tight_share"] = tight / n;
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GenerateStackedScene)
    ->ArgName("occluders")
    ->Arg(5)
    ->Arg(8)
    ->Arg(11)
    ->Arg(15)
    ->Unit(benchmark::kMillisecond);

// push_lateral on the 8-occluder scene: each iteration restores the initial state (a copy into
// preallocated vectors) and pushes the next occluder by 5 cm, alternating left and right
// 5 cm pushes of each of the first `objects` objects but the target in turn, alternating left
// and right, each from the scene's state
void time_pushes(benchmark::State& state, const Scene& s, int objects) {
  std::vector<int> occluders;
  for (int i = 0; i < objects; ++i)
    if (i != s.model.target) occluders.push_back(i);
  laxray::SceneState work = s.state;
  size_t i = 0;
  for (auto _ : state) {
    work.x = s.state.x;
    work.z = s.state.z;
    work.yaw = s.state.yaw;
    const int object = occluders[i % occluders.size()];
    const double d = (i / occluders.size()) & 1 ? -0.05 : 0.05;
    benchmark::DoNotOptimize(laxray::push_lateral(s.model, work, object, d).moved);
    ++i;
  }
}

void BM_PushLateral(benchmark::State& state) {
  const Scene& s = scene_for(static_cast<int>(state.range(0)));
  time_pushes(state, s, static_cast<int>(s.model.object_count()));
}
BENCHMARK(BM_PushLateral)->ArgName("occluders")->Arg(8)->Unit(benchmark::kMicrosecond);

// The same pushes on that scene made stacked: a cube (a third of the occluder's smaller side,
// 4 cm tall) resting at the centre of each occluder, so that every push carries a stack and the
// physics tests levels and support edges (the flat line above is its baseline)
const Scene& stacked_scene_for(int occluders) {
  static std::map<int, std::unique_ptr<Scene>> cache;
  auto& s = cache[occluders];
  if (s) return *s;
  s = std::make_unique<Scene>(scene_for(occluders));
  const size_t n = s->model.object_count();
  s->state.support.assign(n, -1);
  for (size_t i = 0; i < n; ++i) {
    if (static_cast<int>(i) == s->model.target) continue;
    const std::vector<laxray::Vec2> fp = laxray::world_footprint(s->model, s->state, i);
    const laxray::Box2 b = laxray::polygon_bounds({fp.data(), fp.size()});
    const double side = std::min(b.max_x - b.min_x, b.max_z - b.min_z) / 3;
    s->model.add_object(laxray::ObjectKind::kCuboid, laxray::box_footprint(side, side), 0.04,
                        {90, 90, 90});
    s->state.x.push_back(s->state.x[i]);
    s->state.z.push_back(s->state.z[i]);
    s->state.yaw.push_back(0);
    s->state.support.push_back(static_cast<int32_t>(i));
  }
  laxray::validate_scene(*s);
  return *s;
}

void BM_PushLateralStacked(benchmark::State& state) {
  // the floor objects only (the cubes on them ride along)
  const int occluders = static_cast<int>(state.range(0));
  time_pushes(state, stacked_scene_for(occluders),
              static_cast<int>(scene_for(occluders).model.object_count()));
}

BENCHMARK(BM_PushLateralStacked)->ArgName("occluders")->Arg(8)->Unit(benchmark::kMicrosecond);

}  // namespace
