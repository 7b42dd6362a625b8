// relief_bench --part scale (scale_bench.h). The scenes are UV spheres (positions and normals,
// 32-bit indices) written as .gltf + .bin, so that Blender's importer (bench/cycles_compare.py,
// which reads the .gltf JSON) takes the same files; each is generated once into the cache folder.
#include "scale_bench.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "relief/render/renderer.h"
#include "relief/scene/load_scene.h"
#include "relief/scene/scene_instances.h"
#include "relief/tools/peak_memory.h"

namespace {

using namespace relief;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

struct ScaleOptions {
  std::string cache = "scale_cache";
  std::vector<int> sizes = {1, 4, 16};
  int instances = 10000;
  int blender_max = 16;
  std::string bvh = "auto";
};

ScaleOptions parse(int argc, char** argv) {
  ScaleOptions o;
  for (int i = 1; i + 1 < argc; ++i) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--scale-cache") o.cache = v;
    if (a == "--scale-instances") o.instances = std::atoi(v.c_str());
    if (a == "--scale-blender") o.blender_max = std::atoi(v.c_str());
    if (a == "--scale-bvh") o.bvh = v;
    if (a == "--scale-sizes") {
      o.sizes.clear();
      for (size_t p = 0; p < v.size();) {
        o.sizes.push_back(std::atoi(v.c_str() + p));
        p = v.find(',', p);
        if (p == std::string::npos) break;
        ++p;
      }
    }
  }
  return o;
}

// A UV sphere of radius 1 with nlat × nlon quads (2 nlat nlon triangles), written as NAME.gltf +
// NAME.bin with a camera at (0, 0, 3.2) looking down -Z. `instances` > 0: one node with
// EXT_mesh_gpu_instancing placing the sphere on a √instances-square grid of pitch 2.5 in the
// XZ plane, and the camera above it.
void write_sphere(const std::string& dir, const std::string& name, int nlat, int nlon, int instances) {
  const std::string bin = dir + "/" + name + ".bin";
  FILE* f = std::fopen(bin.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write " + bin);
  const uint64_t nv = uint64_t(nlat + 1) * uint64_t(nlon + 1), ni = uint64_t(nlat) * nlon * 6;
  std::vector<float> row;
  for (int pass = 0; pass < 2; ++pass)  // positions, then normals (the same unit vectors)
    for (int i = 0; i <= nlat; ++i) {
      row.clear();
      const double th = M_PI * i / nlat;
      for (int j = 0; j <= nlon; ++j) {
        const double ph = 2 * M_PI * j / nlon;
        row.insert(row.end(), {float(std::sin(th) * std::cos(ph)), float(std::cos(th)), float(-std::sin(th) * std::sin(ph))});
      }
      std::fwrite(row.data(), 4, row.size(), f);
    }
  std::vector<uint32_t> idx;
  for (int i = 0; i < nlat; ++i) {
    idx.clear();
    for (int j = 0; j < nlon; ++j) {
      const uint32_t a = uint32_t(i * (nlon + 1) + j), c = a + uint32_t(nlon + 1);
      idx.insert(idx.end(), {a, c, a + 1, a + 1, c, c + 1});
    }
    std::fwrite(idx.data(), 4, idx.size(), f);
  }
  const int side = int(std::ceil(std::sqrt(double(std::max(instances, 1)))));
  std::vector<float> t;
  for (int k = 0; k < instances; ++k) t.insert(t.end(), {2.5f * float(k % side - side / 2), 0.f, 2.5f * float(k / side - side / 2)});
  std::fwrite(t.data(), 4, t.size(), f);
  std::fclose(f);

  const uint64_t pos_off = 0, nrm_off = nv * 12, idx_off = 2 * nv * 12, t_off = idx_off + ni * 4;
  const uint64_t total = t_off + t.size() * 4;
  std::string views = "{\"buffer\":0,\"byteOffset\":" + std::to_string(pos_off) + ",\"byteLength\":" + std::to_string(nv * 12) +
                      "},{\"buffer\":0,\"byteOffset\":" + std::to_string(nrm_off) + ",\"byteLength\":" +
                      std::to_string(nv * 12) + "},{\"buffer\":0,\"byteOffset\":" + std::to_string(idx_off) +
                      ",\"byteLength\":" + std::to_string(ni * 4) + "}";
  std::string accessors = "{\"bufferView\":0,\"componentType\":5126,\"count\":" + std::to_string(nv) +
                          ",\"type\":\"VEC3\",\"min\":[-1,-1,-1],\"max\":[1,1,1]},{\"bufferView\":1,\"componentType\":5126,"
                          "\"count\":" + std::to_string(nv) + ",\"type\":\"VEC3\"},{\"bufferView\":2,\"componentType\":5125,"
                          "\"count\":" + std::to_string(ni) + ",\"type\":\"SCALAR\"}";
  std::string mesh_node = "{\"mesh\":0}", used;
  // Camera: in front of the single sphere, or high above the grid looking down at 45°.
  std::string camera_node = "{\"camera\":0,\"translation\":[0,0,3.2]}";
  if (instances > 0) {
    views += ",{\"buffer\":0,\"byteOffset\":" + std::to_string(t_off) + ",\"byteLength\":" + std::to_string(t.size() * 4) + "}";
    accessors += ",{\"bufferView\":3,\"componentType\":5126,\"count\":" + std::to_string(instances) + ",\"type\":\"VEC3\"}";
    mesh_node = "{\"mesh\":0,\"extensions\":{\"EXT_mesh_gpu_instancing\":{\"attributes\":{\"TRANSLATION\":3}}}}";
    used = ",\"extensionsUsed\":[\"EXT_mesh_gpu_instancing\"]";
    const float h = 1.25f * float(side);
    camera_node = "{\"camera\":0,\"translation\":[0," + std::to_string(h) + "," + std::to_string(h) +
                  "],\"rotation\":[-0.3826834,0,0,0.9238795]}";
  }
  const std::string json = "{\"asset\":{\"version\":\"2.0\"}" + used +
                           ",\"scene\":0,\"scenes\":[{\"nodes\":[0,1]}],\"nodes\":[" + mesh_node + "," + camera_node +
                           "],\"cameras\":[{\"type\":\"perspective\",\"perspective\":{\"yfov\":0.8,\"znear\":0.01}}],"
                           "\"materials\":[{\"name\":\"grey\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.6,0.6,0.6,1],"
                           "\"metallicFactor\":0,\"roughnessFactor\":0.6}}],\"meshes\":[{\"primitives\":[{\"attributes\":"
                           "{\"POSITION\":0,\"NORMAL\":1},\"indices\":2,\"material\":0}]}],\"buffers\":[{\"uri\":\"" +
                           name + ".bin\",\"byteLength\":" + std::to_string(total) + "}],\"bufferViews\":[" + views +
                           "],\"accessors\":[" + accessors + "]}";
  const std::string path = dir + "/" + name + ".gltf";
  FILE* g = std::fopen(path.c_str(), "w");
  if (!g) throw std::runtime_error("cannot write " + path);
  std::fputs(json.c_str(), g);
  std::fclose(g);
}

// Runs `fn` in a child process and waits; returns the child's exit status.
template <class F>
int in_child(F fn) {
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    int rc = 0;
    try {
      fn();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "scale: %s\n", e.what());
      rc = 1;
    }
    std::fflush(stdout);
    std::_Exit(rc);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

constexpr int kFrame = 96, kFrameSpp = 4;

// One relief case, in this (fresh) process: load, then a 96×96 frame at 4 spp, depth 3 (its
// stats split out the BVH build); peak RSS of the whole process.
void relief_case(const std::string& label, const std::string& path, const std::string& bvh) {
  const auto t0 = Clock::now();
  LoadOptions lo;
  lo.keep_instances = true;
  Scene scene = load_scene(path, lo);
  const double load_s = std::chrono::duration<double>(Clock::now() - t0).count();
  scene.environment.kind = Environment::Kind::Constant;
  scene.environment.color = {0.8f, 0.85f, 1.f};
  Camera cam = scene.cameras.at(0);
  RenderSettings s;
  s.width = s.height = kFrame;
  s.spp = kFrameSpp;
  s.path.max_depth = 3;
  s.progress = false;
  s.bvh_quality = parse_bvh_quality(bvh);
  RenderStats stats;
  render(scene, cam, s, &stats);
  const uint64_t unique = unique_triangle_count(scene), drawn = drawn_triangle_count(scene);
  const double peak = double(peak_rss_bytes());
  std::printf("%-22s %12llu %14llu %8.2f %8.2f %10.1f %9.1f %9.2f\n", label.c_str(), (unsigned long long)unique,
              (unsigned long long)drawn, load_s, stats.bvh_seconds, peak / 1048576.0, peak / double(unique),
              stats.seconds - stats.bvh_seconds);
}

// Blender 3.4 Cycles on the same file (bench/cycles_compare.py render, the same frame size and
// samples): the peak RSS of the Blender process from wait4.
void blender_case(const std::string& label, const std::string& path, const std::string& cache, uint64_t triangles) {
  std::fflush(stdout);
  const std::string out = cache + "/" + label + "_cycles.exr", log = cache + "/" + label + "_cycles.log";
  const std::string script = std::string(RELIEF_SOURCE_DIR) + "/bench/cycles_compare.py";
  const auto t0 = Clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    FILE* l = std::freopen(log.c_str(), "w", stdout);
    (void)l;
    dup2(fileno(stdout), 2);
    const std::string w = std::to_string(kFrame), spp = std::to_string(kFrameSpp);
    execlp("blender", "blender", "-b", "--factory-startup", "--python", script.c_str(), "--", "render", path.c_str(),
           out.c_str(), "--width", w.c_str(), "--height", w.c_str(), "--spp", spp.c_str(), "--depth", "3", "--env",
           "0.8,0.85,1", "--threads", "2", (char*)nullptr);
    std::_Exit(127);
  }
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double peak = double(ru.ru_maxrss) * 1024;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::printf("%-22s Blender failed (status %d), see %s\n", (label + " cycles").c_str(), status, log.c_str());
    return;
  }
  // Cycles' own report: the last "Peak:" of its status lines is the render session's peak (its
  // scene and BVH), the first "(Peak ...)" Blender's whole allocation peak.
  double session_peak = 0, render_s = 0;
  if (FILE* l = std::fopen(log.c_str(), "r")) {
    char line[4096];
    while (std::fgets(line, sizeof line, l)) {
      if (const char* p = std::strrchr(line, ':'); std::strstr(line, "| Mem:") && p) {
        const char* q = std::strstr(line, ", Peak:");
        if (q) session_peak = std::atof(q + 7);
      }
      if (std::strncmp(line, "cycles_render_seconds ", 22) == 0) render_s = std::atof(line + 22);
    }
    std::fclose(l);
  }
  std::printf("%-22s %12llu %14s %8s %8s %10.1f %9.1f %9.2f (process peak; Cycles session peak %.1f MiB; Blender %.1f s incl. import)\n",
              (label + " cycles").c_str(), (unsigned long long)triangles, "", "", "", peak / 1048576.0,
              peak / double(triangles), render_s, session_peak, wall);
}

}  // namespace

int run_scale_bench(int argc, char** argv) {
  const ScaleOptions o = parse(argc, argv);
  fs::create_directories(o.cache);
  struct Case {
    std::string name;
    int nlat, nlon, instances;
    uint64_t triangles;
  };
  std::vector<Case> cases;
  for (int m : o.sizes) {
    // 2 nlat nlon = m million triangles with nlon = 2 nlat.
    const int nlat = int(std::lround(std::sqrt(m * 1e6 / 4)));
    cases.push_back({"sphere_" + std::to_string(m) + "M", nlat, 2 * nlat, 0, uint64_t(2) * nlat * 2 * nlat});
  }
  if (o.instances > 0)
    cases.push_back({"instanced_" + std::to_string(o.instances), 158, 317, o.instances, uint64_t(2) * 158 * 317});
  for (const Case& c : cases) {
    const std::string path = o.cache + "/" + c.name + ".gltf";
    if (fs::exists(path)) continue;
    std::printf("writing %s\n", path.c_str());
    in_child([&] { write_sphere(o.cache, c.name, c.nlat, c.nlon, c.instances); });
  }
  std::printf("relief_bench --part scale: each case in a fresh process; frame %dx%d, %d spp, depth 3, --bvh-quality %s\n",
              kFrame, kFrame, kFrameSpp, o.bvh.c_str());
  std::printf("%-22s %12s %14s %8s %8s %10s %9s %9s\n", "case", "unique tris", "drawn tris", "load s", "BVH s",
              "peak MiB", "B/unique", "render s");
  for (const Case& c : cases) {
    const std::string path = o.cache + "/" + c.name + ".gltf";
    in_child([&] { relief_case(c.name, path, o.bvh); });
    if (c.instances == 0 && o.blender_max > 0 && c.triangles <= uint64_t(o.blender_max) * 1000000ull + 1000000ull)
      blender_case(c.name, path, o.cache, c.triangles);
  }
  return 0;
}
