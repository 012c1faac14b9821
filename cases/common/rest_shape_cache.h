#pragma once
// `Coupling/Rest shape = auto`: the shape the scene's own cell relaxes to as particles only, made
// by running that relaxation once (the scene with `Model = particles`, no thermal noise, no
// binding kinetics, `Relaxation/Only`) and kept in a cache folder keyed by everything that
// shapes it, so that every later coupled run of the same cell (other seeds, probes, patch radii,
// bulks) reads it instead (docs/coupling.md, Rest shape).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::particles
{
  struct CellPatchParameters;
}

namespace cellmech
{
  class Scene;
  class ResultSink;
  struct ParameterOverride;
  struct RunContext;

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
    /// Set by the case: the entries that set its relaxation's length (each gets `steps`), and
    /// the entries (or "Section/" prefixes) that act only after the relaxation, left out of the
    /// cache key beside those rest_shape_key() always leaves out.
    std::vector<std::string> relaxation_length_entries;
    std::vector<std::string> entries_after_relaxation;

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
  /// every parameter that can change the relaxed cell. Left out: Output, Units, the coupled and
  /// continuum sections, and `after_relaxation` (entries, or "Section/" prefixes, that act only
  /// after the relaxation: a probe's speed, the suction).
  std::string
  rest_shape_key(const dealii::ParameterHandler &relaxation_prm,
                 const std::vector<std::string> &after_relaxation = {});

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

  /// How a coupled run starts: the rest shape `auto` made or read (none for a file or the
  /// sphere), and the relaxation length that replaces the case's own (with a rest shape and
  /// `Relaxation steps in rest shape` > 0).
  struct RestShapeStart
  {
    std::optional<RestShape>    made_or_cached;
    std::optional<unsigned int> relaxation_steps;
  };

  /// A coupled case's start before its run: with `Coupling/Rest shape = auto`,
  /// ensure_rest_shape() of the run's scene, whose state then becomes `patch`'s rest-shape file.
  RestShapeStart
  start_in_rest_shape(const RunContext               &context,
                      const RestShapeRecipe          &recipe,
                      particles::CellPatchParameters &patch);

  /// With `auto`: `rest_shape_seconds` (what making it cost this run, 0 from the cache, for the
  /// speed of a coupled run against its particles-only scene) and the headline that names the
  /// state. Nothing otherwise.
  void
  report_rest_shape(ResultSink &results, const RestShapeStart &start);
} // namespace cellmech
