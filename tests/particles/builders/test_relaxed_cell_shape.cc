// The rest shape of a particles-only cell (particles/builders/relaxed_cell_shape.h) and a patch
// that starts in it (Coupling/Rest shape): a state whose membrane is a linear map of the built
// sphere is read back exactly (volume by the map's determinant, the surface along rays), the
// patch is cut where its particles start, built where they were built, and moved there.

#include "particles/builders/cell_patch.h"
#include "particles/builders/relaxed_cell_shape.h"
#include "particles/builders/whole_cell.h"
#include "particles/core/parameter_error.h"
#include "particles/io/hdf5_file.h"

#include <Eigen/Dense>

#include "small_cell.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

using namespace cellmech::particles;

namespace
{
  using test_cells::cell_species;
  WholeCellParameters
  small_cell()
  {
    return test_cells::small_cell_parameters();
  }

  /// The built cell of `p` with its membrane mapped by x -> c + L (x - c) and its network
  /// shifted by `shift`, written as a state file (as a relaxed particle cell would be).
  std::filesystem::path
  write_state(const WholeCellParameters &p,
              const Eigen::Matrix3d     &L,
              const Eigen::Vector3d     &shift,
              const std::string         &name)
  {
    ParticleSystem            system(cell_species());
    const WholeCell           cell = build_whole_cell(system, p);
    const auto                path = std::filesystem::temp_directory_path() / name;
    std::vector<double>       x, y, z;
    std::vector<std::uint8_t> species;
    for (std::uint32_t id = 0; id < system.size(); ++id)
      {
        const auto      i = system.index(id);
        Eigen::Vector3d r(system.x[i], system.y[i], system.z[i]);
        r = system.species[i] == 0 ? Eigen::Vector3d(p.centre + L * (r - p.centre)) : r + shift;
        x.push_back(r.x());
        y.push_back(r.y());
        z.push_back(r.z());
        species.push_back(system.species[i]);
      }
    cellmech::particles::io::Hdf5File h5(path, cellmech::particles::io::Hdf5File::Mode::create);
    h5.write("x", x);
    h5.write("y", y);
    h5.write("z", z);
    h5.write("species", species);
    h5.close();
    return path;
  }

  const Eigen::Matrix3d stretch = Eigen::Vector3d(1.1, 1.05, 0.9).asDiagonal();
} // namespace

TEST(RelaxedCellShape, AMappedSphereIsReadBackExactly)
{
  const WholeCellParameters p     = small_cell();
  const SpeciesTable        table = cell_species();
  const Eigen::Vector3d     shift = Eigen::Vector3d(0.1, 0, -0.05);
  const auto built  = write_state(p, Eigen::Matrix3d::Identity(), {0, 0, 0}, "rest_built.h5");
  const auto mapped = write_state(p, stretch, shift, "rest_mapped.h5");
  const RelaxedCellShape as_built(built, p, table);
  const RelaxedCellShape shape(mapped, p, table);
  EXPECT_EQ(shape.membrane_vertices(), 200u);
  EXPECT_NEAR(as_built.volume_strain(), 0.0, 1e-14);
  EXPECT_NEAR(as_built.area_strain(), 0.0, 1e-14);
  // A linear map scales every signed tetrahedron, so the volume, by its determinant.
  EXPECT_NEAR(shape.volume_strain(), stretch.determinant() - 1, 1e-12);
  EXPECT_GT(shape.area_strain(), 0.0);

  // Along every ray the mapped surface is the map of the built one: the point of the mapped
  // membrane in direction d is c + L (s - c), s the built membrane's point in direction L^-1 d.
  std::mt19937                     rng(3);
  std::normal_distribution<double> normal;
  double                           worst = 0;
  for (int k = 0; k < 200; ++k)
    {
      const Eigen::Vector3d d(normal(rng), normal(rng), normal(rng));
      const Eigen::Vector3d expected =
          p.centre + stretch * (as_built.surface_point(stretch.inverse() * d) - p.centre);
      worst = std::max(worst, (shape.surface_point(d) - expected).norm());
    }
  EXPECT_LT(worst, 1e-10);
  std::cout << "mapped sphere: volume strain " << shape.volume_strain()
            << " (det L - 1 = " << stretch.determinant() - 1 << "), area strain "
            << shape.area_strain() << ", surface points off by at most " << worst << "\n";
  // The built polyhedron's vertices lie on the sphere, its faces inside it.
  for (const Eigen::Vector3d &d : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 2, 0.5)})
    {
      EXPECT_LE(as_built.surface_radius(d), p.radius + 1e-12);
      EXPECT_GT(as_built.surface_radius(d), 0.97 * p.radius);
    }

  // The network comes back particle for particle.
  ParticleSystem  system(table);
  const WholeCell cell = build_whole_cell(system, p);
  ASSERT_EQ(shape.network_size(), system.size() - 200);
  for (std::size_t k = 0; k < shape.network_size(); ++k)
    {
      const auto i = system.index(static_cast<std::uint32_t>(200 + k));
      EXPECT_EQ(shape.network_species(k), system.species[i]);
      EXPECT_NEAR(
          (shape.network_position(k) - Eigen::Vector3d(system.x[i], system.y[i], system.z[i]))
              .norm(),
          shift.norm(),
          1e-12);
    }
  std::filesystem::remove(built);
  std::filesystem::remove(mapped);
}

TEST(RelaxedCellShape, PatchIsCutAndPlacedInTheRestShape)
{
  const WholeCellParameters p     = small_cell();
  const Eigen::Vector3d     shift = Eigen::Vector3d(0, 0, -0.1);
  const auto                path  = write_state(p, stretch, shift, "rest_patch.h5");
  CellPatchParameters       pp;
  pp.patch_radius    = 1.5;
  pp.shell_width     = 0.5;
  pp.rest_shape_file = path.string();
  ParticleSystem  system(cell_species());
  const CellPatch patch = build_cell_patch(system, p, pp);
  ASSERT_TRUE(patch.rest_shape);
  const RelaxedCellShape &shape = *patch.rest_shape;
  // c: the relaxed membrane on the axis (+z, where the map shrinks the cell by 0.9).
  EXPECT_NEAR((patch.centre - p.centre).z(), shape.surface_radius(Eigen::Vector3d::UnitZ()), 1e-14);
  EXPECT_LT((patch.centre - p.centre).z(), 0.91 * p.radius);
  ASSERT_EQ(patch.reference_positions.size(), patch.ids.size());
  const std::size_t n_membrane = patch.cell.mesh.n_vertices();
  ASSERT_TRUE(patch.cell.network.has_value());
  EXPECT_GT(patch.ids.size(), n_membrane);
  for (std::size_t k = 0; k < patch.ids.size(); ++k)
    {
      const auto            i = system.index(patch.ids[k]);
      const Eigen::Vector3d built(system.x[i], system.y[i], system.z[i]);
      const Eigen::Vector3d start = patch.reference_positions[k];
      // Selected, and measured, where it starts.
      EXPECT_LT((start - patch.centre).norm(), patch.outer_radius());
      EXPECT_NEAR(patch.distance[k], (start - patch.centre).norm(), 1e-14);
      if (k < n_membrane)
        {
          // Built on the sphere, started on the relaxed membrane along the same ray.
          EXPECT_NEAR((built - p.centre).norm(), p.radius, 1e-9);
          EXPECT_NEAR((start - p.centre).norm(), shape.surface_radius(built - p.centre), 1e-12);
          EXPECT_NEAR(
              (start - p.centre).normalized().dot((built - p.centre).normalized()), 1.0, 1e-12);
        }
      else
        EXPECT_NEAR((start - built - shift).norm(), 0.0, 1e-12);
    }
  move_to_rest_shape(patch, system);
  for (std::size_t k = 0; k < patch.ids.size(); ++k)
    {
      const auto i = system.index(patch.ids[k]);
      EXPECT_EQ(Eigen::Vector3d(system.x[i], system.y[i], system.z[i]),
                patch.reference_positions[k]);
    }
  std::filesystem::remove(path);
}

TEST(RelaxedCellShape, AnotherCellOrAMissingFileIsRefused)
{
  const WholeCellParameters p     = small_cell();
  const auto                path  = write_state(p, stretch, {0, 0, 0}, "rest_other.h5");
  auto                      build = [&](const WholeCellParameters &cell, const std::string &file) {
    CellPatchParameters pp;
    pp.patch_radius    = 1.5;
    pp.shell_width     = 0.5;
    pp.rest_shape_file = file;
    ParticleSystem system(cell_species());
    return build_cell_patch(system, cell, pp);
  };
  auto refused =
      [&](const WholeCellParameters &cell, const std::string &file, const std::string &reason) {
        try
          {
            build(cell, file);
            ADD_FAILURE() << "accepted: " << reason;
          }
        catch (const ParameterError &e)
          {
            const std::string what = e.what();
            EXPECT_NE(what.find("Coupling/Rest shape"), std::string::npos) << what;
            EXPECT_NE(what.find(reason), std::string::npos) << what;
            EXPECT_EQ(what.find('\n'), std::string::npos) << what;
            std::cout << "refused: " << what << "\n";
          }
      };
  EXPECT_NO_THROW(build(p, path.string()));
  WholeCellParameters other_seed = p;
  other_seed.network.seed        = 2;
  refused(other_seed, path.string(), "another Cytoskeleton seed");
  WholeCellParameters other_size = p;
  other_size.network.n_beads     = 110;
  refused(other_size, path.string(), "is not the scene's");
  refused(p, (std::filesystem::temp_directory_path() / "no_such_state.h5").string(), "cannot read");
  WholeCellParameters elsewhere = p;
  elsewhere.centre              = Eigen::Vector3d(50, 5, 5);
  refused(elsewhere, path.string(), "does not enclose");
  std::filesystem::remove(path);
}
