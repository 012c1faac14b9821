#pragma once
// `Coupling/Rest shape = auto`: the shape the scene's own cell relaxes to as particles only, made
// by running that relaxation once (the scene with `Model = particles`, no thermal noise, no
// binding kinetics, `Relaxation/Only`) and kept in a cache folder keyed by everything that
// shapes it, so that every later coupled run of the same cell (other seeds, probes, patch radii,
// bulks) reads it instead (docs/coupling.md, Rest shape).

#include <filesystem>
#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech
{
  class Scene;
  struct ParameterOverride;

  /// How `auto` makes a rest shape: the particles-only relaxation's length, friction and membrane
  /// resolution, and where the shapes are kept; and how long a coupled cell that starts in a rest
  /// shape relaxes (all in `Coupling`).
  struct RestShapeRecipe
  {
    unsigned int          vertices = 0; ///< 0: the scene's Cell/Membrane vertices
    unsigned long long    steps    = 10000;
    double                friction = 1;
    std::filesystem::path cache    = "results/rest_shapes";
    /// The coupled run's own relaxation when it starts in a rest shape (0: the scene's).
    unsigned int relaxation_steps = 0;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);

    /// The --set options that turn the scene into the particles-only relaxation that makes the
    /// rest shape (after the scene's own overrides, so they win).
    std::vector<ParameterOverride>
    relaxation_overrides() const;
  };

  /// Where a rest shape came from.
  struct RestShape
  {
    std::filesystem::path state;           ///< the relaxed_state.h5 to start from
    std::string           key;             ///< the cache entry's name (a hash of its parameters)
    bool                  made    = false; ///< made now (false: read from the cache)
    double                seconds = 0;     ///< wall seconds spent making it now
  };

  /// The cache key of a particles-only relaxation scene: a hash of the program's version and of
  /// every parameter that can change the relaxed cell. Left out: Output, Units, Analysis, the
  /// coupled and continuum sections, and the probe's speed and travel (used after the
  /// relaxation only).
  std::string
  rest_shape_key(const dealii::ParameterHandler &relaxation_prm);

  /// The rest shape of `scene`'s cell: from the cache when it is there, else made now with
  /// `recipe` (an interrupted making resumes the next time; concurrent runs of one cell wait for
  /// the one that makes it). Under an MPI launcher rank 0 makes it while the others wait.
  /// Throws InputError for a scene whose relaxation scene is refused and RunFailure when the
  /// relaxation fails, each naming Coupling/Rest shape.
  RestShape
  ensure_rest_shape(const Scene           &scene,
                    const RestShapeRecipe &recipe,
                    unsigned int           threads,
                    bool                   quiet);
} // namespace cellmech
