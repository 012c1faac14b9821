#pragma once
// Scene files: the .prm (or .json) file that describes one virtual experiment, plus the --set
// overrides from the command line. Reading goes through deal.II's ParameterHandler; this file adds
// the two-pass reading (first the top-level `Case`, then everything the case declares) and turns
// every way the input can be wrong into one InputError line "<file>:<line>: <parameter>: <reason>".
// A .prm scene may `include FILE` a fragment (resolved against the including file's folder); the
// fragment's lines are read in place of the include line and errors in them name the fragment's
// file and line.

#include "cases/common/json.h"

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace dealii
{
  class ParameterHandler;
} // namespace dealii

namespace cellmech
{
  /// "Section/Subsection/Name", the spelling used in messages and by --set.
  std::string
  join_parameter_path(const std::vector<std::string> &path);

  /// One declared parameter as the ParameterHandler describes it.
  struct ParameterInfo
  {
    std::vector<std::string> path; ///< enclosing subsections, then the name
    std::string              value;
    std::string              default_value;
    std::string              pattern_description;
    std::string              documentation;

    /// The unit at the start of the documentation ("[um] Radius of ..." -> "um"), or "".
    std::string
    unit() const;

    /// The documentation without its leading "[unit] ".
    std::string
    description() const;
  };

  /// Every parameter and subsection declared in a ParameterHandler, with current values, in the
  /// handler's (alphabetical) order. deal.II 9.4 has no API to walk the declarations, so this reads
  /// the handler's own JSON description of itself.
  class ParameterCatalog
  {
  public:
    explicit ParameterCatalog(const dealii::ParameterHandler &prm);

    const std::vector<ParameterInfo> &
    parameters() const
    {
      return entries;
    }

    /// The parameter at `path`, or nullptr.
    const ParameterInfo *
    find(const std::vector<std::string> &path) const;

    bool
    is_subsection(const std::vector<std::string> &path) const;

    /// The parameters and subsections directly inside `subsection` (empty: top level).
    std::vector<std::string>
    names_in(const std::vector<std::string> &subsection) const;

  private:
    std::vector<ParameterInfo>            entries;
    std::map<std::string, std::size_t>    index_of_entry;
    std::vector<std::vector<std::string>> subsections;
  };

  /// The resolved parameters as a JSON object nested by subsection. Integer, Double and Bool
  /// parameters become JSON numbers and booleans, everything else stays a string.
  JsonValue
  parameters_to_json(const dealii::ParameterHandler &prm);

  /// One `--set 'Section/Name=value'` from the command line.
  struct ParameterOverride
  {
    std::vector<std::string> path;
    std::string              value;

    /// Throws InputError when `argument` is not of the form PATH=VALUE.
    static ParameterOverride
    parse(const std::string &argument);
  };

  class SceneLineIndex;

  /// Where a line of a scene comes from: the file as it is named in messages, and its line there.
  struct SceneSource
  {
    std::string  file;
    unsigned int line = 0;
  };

  /// A scene file and the overrides that apply on top of it.
  ///
  /// In a .prm scene a line `include FILE` reads the parameter file FILE in its place, as if its
  /// lines stood there; a relative FILE is resolved against the folder of the file that includes
  /// it (not the working folder). An included file may include further files (no cycles, at most
  /// 16 deep); it must close every subsection it opens and no more. A missing or unreadable file is
  /// an InputError naming the including file and line. Later lines win, so a scene can include a
  /// fragment and then override some of its values. JSON scenes have no include.
  class Scene
  {
  public:
    /// Opens and indexes the file and the files it includes; throws InputError when one cannot
    /// be read.
    Scene(std::filesystem::path file, std::vector<ParameterOverride> overrides);
    ~Scene();

    const std::filesystem::path &
    file() const
    {
      return scene_file;
    }

    /// The --set overrides, in the order they apply.
    const std::vector<ParameterOverride> &
    parameter_overrides() const
    {
      return overrides;
    }

    /// First pass: the value of the top-level `Case` parameter (after overrides), checked against
    /// the registered case names.
    std::string
    case_name(const std::vector<std::string> &registered_cases) const;

    /// Where the value of `path` came from, for a message: ("--set", 0) when a --set names it,
    /// else the file and the line of its last 'set' (0 when the file does not set it, or is JSON).
    std::pair<std::string, unsigned int>
    origin_of(const std::vector<std::string> &path) const;

    /// Whether a --set or a 'set' line of the file gives `path` a value; not known (nullopt) for a
    /// JSON file without such a --set.
    std::optional<bool>
    sets(const std::vector<std::string> &path) const;

    /// Declare the top-level `Case` parameter as a selection of the registered cases.
    static void
    declare_case_parameter(dealii::ParameterHandler       &prm,
                           const std::vector<std::string> &registered_cases,
                           const std::string              &default_case);

    /// Second pass: read the file into `prm`, which holds every declaration of the case, apply the
    /// overrides, and check each resolved value against its pattern.
    void
    parse(dealii::ParameterHandler &prm) const;

  private:
    void
    read_file(dealii::ParameterHandler &prm, bool skip_undefined) const;
    void
    read_prm_file(dealii::ParameterHandler &prm, bool skip_undefined) const;
    void
    read_json_file(dealii::ParameterHandler &prm, bool skip_undefined) const;
    void
    apply_overrides(dealii::ParameterHandler &prm, bool only_case) const;
    void
    validate(const dealii::ParameterHandler &prm) const;

    bool
    is_json() const;

    /// The file and line that line `line` of the expanded contents came from (line 0: the scene
    /// file itself, no line).
    SceneSource
    source_of(unsigned int line) const;

    std::filesystem::path           scene_file;
    std::string                     file_label; ///< the file as the user spelled it
    std::string                     contents;   ///< with every include expanded
    std::vector<SceneSource>        sources;    ///< per physical line of `contents`
    std::vector<ParameterOverride>  overrides;
    std::unique_ptr<SceneLineIndex> line_index;
  };
} // namespace cellmech
