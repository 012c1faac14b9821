// Faults during a run, tried on purpose (docs/reliability.md): a NaN injected into a force term and
// a membrane bond moved past l_max stop the run with an InstabilityError that names the term or
// bond, the particle and the step, and the last good state is saved with finite values; a
// checkpoint of an older format or a truncated one is refused with one line naming the file before
// the engine's state changes; a checkpoint write that fails (the file-size limit, as a full disk)
// leaves the previous checkpoint as it was and no temporary file.

#include "fluid_fixture.h"

#include "particles/io/hdf5_file.h"
#include "particles/membrane/membrane_mesh.h"
#include "particles/membrane/membrane_wlc_pow.h"

#include <gtest/gtest.h>

#include <hdf5.h>
#include <sys/resource.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

using namespace cellmech::particles;
using cellmech::particles::testing::Fluid;
namespace fs = std::filesystem;

namespace
{
  /// A test-only force term: nothing, until `at_step`, when particle `id` gets a NaN force.
  class InjectedNan : public ForceTerm
  {
  public:
    InjectedNan(const std::uint64_t at_step, const std::uint32_t id)
        : at_step(at_step)
        , id(id)
    {
    }
    std::string
    name() const override
    {
      return "injected nan";
    }
    void
    compute(const ForceContext &context, ForceBuffer &forces) override
    {
      if (context.step == at_step)
        forces.add(context.system.index(id), std::numeric_limits<double>::quiet_NaN(), 0, 0);
    }

  private:
    std::uint64_t at_step;
    std::uint32_t id;
  };

  void
  expect_finite_state(const fs::path &file)
  {
    ASSERT_TRUE(fs::exists(file)) << file;
    io::Hdf5File h5(file, io::Hdf5File::Mode::read);
    for (const char *name : {"x", "y", "z", "vx", "vy", "vz"})
      for (const double v : h5.read<double>(name))
        ASSERT_TRUE(std::isfinite(v)) << name << " in " << file;
  }

  std::string
  contents_of(const fs::path &file)
  {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
} // namespace

TEST(EngineFaults, NanInAForceTermNamesTheTermParticleAndStep)
{
  const fs::path last = fs::temp_directory_path() / "cellmech_fault_nan_last_good.h5";
  fs::remove(last);
  Fluid fluid(5.0, 3.0, 25.0, 4.5, 0.01, 3);
  fluid.engine->set_failure_state_path(last);
  fluid.engine->add_force_term(std::make_unique<InjectedNan>(25, 7));
  try
    {
      for (int s = 0; s < 100; ++s)
        fluid.engine->step();
      FAIL() << "no InstabilityError for a NaN force";
    }
  catch (const InstabilityError &e)
    {
      const std::string what = e.what();
      std::cout << what << "\n";
      EXPECT_NE(what.find("force term 'injected nan' gave a non-finite force (NaN or inf) on "
                          "particle 7 (fluid)"),
                std::string::npos)
          << what;
      EXPECT_NE(what.find("at step 25"), std::string::npos) << what;
      EXPECT_NE(what.find("last good state (step 0) saved to " + last.string()), std::string::npos)
          << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  expect_finite_state(last);
  fs::remove(last);
}

TEST(EngineFaults, MembraneBondPastLmaxNamesTheBondAndStep)
{
  const fs::path last = fs::temp_directory_path() / "cellmech_fault_wlc_last_good.h5";
  fs::remove(last);
  SpeciesTable species;
  species.add("membrane", 1.0);
  ParticleSystem        system(species);
  const Eigen::Vector3d centre(10, 10, 10);
  MembraneMesh          mesh = icosphere(1.5, 1, centre);
  mesh.add_to_system(system, 0);
  Engine::Parameters p;
  p.time_step         = 0.001;
  p.snapshot_interval = 10;
  Engine engine(system, Box({{20, 20, 20}}, {{false, false, false}}), p);
  engine.add_force_term(
      std::make_unique<MembraneWlcPow>(mesh, system, engine.box(), MembraneWlcPow::Parameters{}));
  engine.set_failure_state_path(last);
  engine.setup();
  for (int s = 0; s < 20; ++s)
    engine.step();
  // A load no time step survives: vertex 0 moved 2.5 outward, its bonds past l_max = 2.2 l0.
  ParticleSystem       &state = engine.system();
  const auto            i     = state.index(mesh.particle_id[0]);
  const Eigen::Vector3d r(state.x[i], state.y[i], state.z[i]);
  const Eigen::Vector3d pulled = r + 2.5 * (r - centre).normalized();
  state.x[i] = pulled[0], state.y[i] = pulled[1], state.z[i] = pulled[2];
  try
    {
      engine.step();
      FAIL() << "no InstabilityError for a bond pulled past l_max";
    }
  catch (const InstabilityError &e)
    {
      const std::string what = e.what();
      std::cout << what << "\n";
      EXPECT_NE(what.find("membrane WLC bond between particles " +
                          std::to_string(mesh.particle_id[0]) + " and "),
                std::string::npos)
          << what;
      EXPECT_NE(what.find(">= l_max"), std::string::npos) << what;
      EXPECT_NE(what.find(" at step 21"), std::string::npos) << what;
      EXPECT_NE(what.find("last good state (step 20) saved to " + last.string()), std::string::npos)
          << what;
    }
  expect_finite_state(last);
  fs::remove(last);
}

TEST(EngineFaults, CheckpointOfAnOlderFormatIsRefusedBeforeTheStateChanges)
{
  const fs::path checkpoint = fs::temp_directory_path() / "cellmech_fault_old_format.h5";
  Fluid          writer(5.0, 3.0, 25.0, 4.5, 0.01, 4);
  for (int s = 0; s < 20; ++s)
    writer.engine->step();
  writer.engine->write_checkpoint(checkpoint);
  {
    // Checkpoints written before format versions existed carry no format_version.
    const hid_t file = H5Fopen(checkpoint.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    ASSERT_GE(H5Adelete(file, "format_version"), 0);
    H5Fclose(file);
  }
  const std::string before = contents_of(checkpoint);

  Fluid reader(5.0, 3.0, 25.0, 4.5, 0.01, 4);
  try
    {
      reader.engine->read_checkpoint(checkpoint);
      FAIL() << "an old checkpoint was read";
    }
  catch (const io::Hdf5Error &e)
    {
      EXPECT_EQ(std::string(e.what()),
                checkpoint.string() +
                    ": checkpoint format 0 (an older cellmech), this cellmech reads format 1; "
                    "start the run afresh");
    }
  EXPECT_EQ(reader.system.step, 0u);
  EXPECT_EQ(contents_of(checkpoint), before);
  fs::remove(checkpoint);
}

TEST(EngineFaults, TruncatedCheckpointIsRefusedNamingTheFile)
{
  const fs::path checkpoint = fs::temp_directory_path() / "cellmech_fault_truncated.h5";
  Fluid          writer(5.0, 3.0, 25.0, 4.5, 0.01, 5);
  writer.engine->write_checkpoint(checkpoint);
  fs::resize_file(checkpoint, fs::file_size(checkpoint) / 2);

  Fluid                     reader(5.0, 3.0, 25.0, 4.5, 0.01, 5);
  const std::vector<double> x = reader.system.x;
  try
    {
      reader.engine->read_checkpoint(checkpoint);
      FAIL() << "a truncated checkpoint was read";
    }
  catch (const io::Hdf5Error &e)
    {
      const std::string what = e.what();
      EXPECT_EQ(what, checkpoint.string() + ": not a readable HDF5 file") << what;
    }
  EXPECT_TRUE(reader.system.x == x);
  fs::remove(checkpoint);
}

TEST(EngineFaults, FailedCheckpointWriteLeavesThePreviousOneAndNoTemporary)
{
  const fs::path folder = fs::temp_directory_path() / "cellmech_fault_full_disk";
  fs::remove_all(folder);
  fs::create_directories(folder);
  const fs::path checkpoint = folder / "checkpoint.h5";
  Fluid          fluid(5.0, 3.0, 25.0, 4.5, 0.01, 6);
  fluid.engine->write_checkpoint(checkpoint);
  const std::string good = contents_of(checkpoint);

  // A file-size limit below the checkpoint's size: writes beyond it fail with EFBIG, as on a full
  // disk (SIGXFSZ ignored, as a full disk sends no signal).
  for (int s = 0; s < 10; ++s)
    fluid.engine->step();
  const auto previous_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit     previous_limit{};
  getrlimit(RLIMIT_FSIZE, &previous_limit);
  rlimit limit   = previous_limit;
  limit.rlim_cur = good.size() / 2;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limit), 0);
  std::string what;
  try
    {
      fluid.engine->write_checkpoint(checkpoint);
    }
  catch (const io::Hdf5Error &e)
    {
      what = e.what();
    }
  setrlimit(RLIMIT_FSIZE, &previous_limit);
  std::signal(SIGXFSZ, previous_handler);

  std::cout << what << "\n";
  EXPECT_EQ(what.rfind(checkpoint.string() + ".tmp: ", 0), 0u) << what;
  EXPECT_EQ(contents_of(checkpoint), good);
  EXPECT_FALSE(fs::exists(checkpoint.string() + ".tmp"));
  fs::remove_all(folder);
}
