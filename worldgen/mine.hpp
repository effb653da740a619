#pragma once
/// A generated mine: plan, truth topology and mesh, from one settings struct and one seed.
#include <cstdint>

#include "common/geometry.hpp"
#include "worldgen/gvd.hpp"
#include "worldgen/mesh.hpp"
#include "worldgen/mesh_check.hpp"
#include "worldgen/plan.hpp"


namespace mineloop::worldgen {

/// Wall time of each generation step [s] (for reports; not part of any output file).
struct GenerationTiming {
  double plan = 0.0, topology = 0.0, mesh = 0.0, mesh_check = 0.0;
};

struct Mine {
  Plan plan;
  StressLayout stress;
  Topology topology;   ///< ground truth: for grading only, never for matching
  TriMesh mesh;
  MeshReport mesh_report;
  GenerationTiming timing;
};

struct GenerateOptions {
  MeshSettings mesh;
  GvdSettings gvd;
  bool check_self_intersections = false;  ///< slow on large meshes
};

/// Draws the stress layout, builds the plan, its truth topology and its mesh.
/// Throws InputError on impossible geometry.
Mine generateMine(const MineSettings& settings, std::uint64_t seed,
                  const GenerateOptions& options = {});

/// The truth topology and mesh of a plan already made (a plan file's, say).
Mine buildMine(Plan plan, const GenerateOptions& options = {});

/// As above with an explicit stress layout (tests, reproduction).
Mine generateMine(const MineSettings& settings, const StressLayout& stress, std::uint64_t seed,
                  const GenerateOptions& options = {});

/// The GVD obstacles of a plan: the boundary rib and every pillar (clutter is not topology).
std::vector<GvdObstacle> gvdObstacles(const Plan& plan);

}  // namespace mineloop::worldgen
