#include "cases/common/scene.h"

#include "cases/common/errors.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/patterns.h>

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>

namespace cellmech
{
  namespace
  {
    std::string
    trim(const std::string &text)
    {
      const auto first = text.find_first_not_of(" \t\r\n");
      if (first == std::string::npos)
        return "";
      const auto last = text.find_last_not_of(" \t\r\n");
      return text.substr(first, last - first + 1);
    }


    bool
    starts_with(const std::string &text, const char *prefix)
    {
      return text.compare(0, std::strlen(prefix), prefix) == 0;
    }


    /// Why `text` is not text a scene may hold ("" when it is): a NUL byte or a byte sequence that
    /// is not UTF-8. deal.II and boost pass such bytes on until a JSON writer refuses them deep
    /// inside the program (an internal error, found by tests/fuzz/scene_fuzz.cc).
    std::string
    not_text(const std::string &text)
    {
      std::size_t i = 0;
      while (i < text.size())
        {
          const auto byte   = static_cast<unsigned char>(text[i]);
          const int  length = byte < 0x80           ? 1
                              : (byte >> 5) == 0x6  ? 2
                              : (byte >> 4) == 0xe  ? 3
                              : (byte >> 3) == 0x1e ? 4
                                                    : 0;
          bool       valid  = length > 0 && byte != 0 && i + length <= text.size();
          for (int k = 1; valid && k < length; ++k)
            valid = (static_cast<unsigned char>(text[i + k]) >> 6) == 0x2;
          if (!valid)
            {
              std::ostringstream why;
              why << (byte == 0 ? "a NUL byte" : "not UTF-8 text (byte 0x") << std::hex
                  << std::uppercase;
              if (byte != 0)
                why << static_cast<unsigned int>(byte) << ")";
              why << std::dec << " at column " << i + 1;
              return why.str();
            }
          i += static_cast<std::size_t>(length);
        }
      return "";
    }


    /// A number in `value` (a list, a tuple, a single value) that strtod reads only with ERANGE: a
    /// magnitude beyond a double's range or below its smallest normal value (1e-320). Patterns
    /// accept some of them, deal.II's get_double() then refuses them with an exception.
    std::optional<std::string>
    out_of_range_number(const std::string &value)
    {
      std::size_t start = 0;
      while (start < value.size())
        {
          const std::size_t end   = std::min(value.find_first_of(" ,;:|\t", start), value.size());
          const std::string token = value.substr(start, end - start);
          if (!token.empty())
            {
              char *parsed = nullptr;
              errno        = 0;
              std::strtod(token.c_str(), &parsed);
              if (errno == ERANGE && parsed == token.c_str() + token.size())
                return token;
            }
          start = end + 1;
        }
      return std::nullopt;
    }


    std::string
    join(const std::vector<std::string> &names, const std::string &separator)
    {
      std::string joined;
      for (const auto &name : names)
        joined += (joined.empty() ? "" : separator) + name;
      return joined;
    }


    std::string
    pattern_mismatch(const std::string &value, const std::string &pattern_description)
    {
      return "value '" + value + "' does not match " + pattern_description;
    }


    /// Enter the subsections of `path` (all but its last element) and leave them again on
    /// destruction, also when ParameterHandler::set() throws.
    class ScopedSubsections
    {
    public:
      ScopedSubsections(dealii::ParameterHandler &prm, const std::vector<std::string> &path)
          : prm(prm)
          , depth(path.size() - 1)
      {
        for (std::size_t i = 0; i < depth; ++i)
          prm.enter_subsection(path[i]);
      }

      ~ScopedSubsections()
      {
        for (std::size_t i = 0; i < depth; ++i)
          prm.leave_subsection();
      }

      ScopedSubsections(const ScopedSubsections &) = delete;
      ScopedSubsections &
      operator=(const ScopedSubsections &) = delete;

    private:
      dealii::ParameterHandler &prm;
      const std::size_t         depth;
    };


    /// Why `path` is not a parameter, for the message: which names its subsection does declare.
    std::string
    unknown_parameter_reason(const ParameterCatalog         &catalog,
                             const std::vector<std::string> &path,
                             const std::string              &what)
    {
      const std::vector<std::string> parent(path.begin(), path.end() - 1);
      std::string                    reason = "unknown " + what;
      if (parent.empty() || catalog.is_subsection(parent))
        {
          std::vector<std::string> known = catalog.names_in(parent);
          const std::size_t        shown = 12;
          const bool               more  = known.size() > shown;
          if (more)
            known.resize(shown);
          if (!known.empty())
            reason += " (" + (parent.empty() ? std::string("the top level") : join(parent, "/")) +
                      " declares: " + join(known, ", ") + (more ? ", ..." : "") + ")";
        }
      else
        {
          // Name the first subsection on the path that does not exist.
          std::vector<std::string> prefix;
          for (const std::string &component : parent)
            {
              prefix.push_back(component);
              if (!catalog.is_subsection(prefix))
                break;
            }
          reason += " (there is no subsection " + join(prefix, "/") + ")";
        }
      return reason;
    }


    /// Set one parameter given by its full path, translating a pattern mismatch into an InputError
    /// located at `file`:`line`.
    void
    set_parameter(dealii::ParameterHandler       &prm,
                  const ParameterCatalog         &catalog,
                  const std::vector<std::string> &path,
                  const std::string              &value,
                  const std::string              &file,
                  const unsigned int              line)
    {
      const ParameterInfo *info = catalog.find(path);
      if (info == nullptr)
        throw InputError::at(file,
                             line,
                             join_parameter_path(path),
                             catalog.is_subsection(path)
                                 ? "is a subsection, not a parameter"
                                 : unknown_parameter_reason(catalog, path, "parameter"));

      ScopedSubsections in_subsection(prm, path);
      try
        {
          prm.set(path.back(), value);
        }
      catch (const dealii::ParameterHandler::ExcValueDoesNotMatchPattern &)
        {
          throw InputError::at(file,
                               line,
                               join_parameter_path(path),
                               pattern_mismatch(value, info->pattern_description));
        }
    }


    /// The statement on a line of a parameter file, read as ParameterHandler::scan_line() reads
    /// it: the comment removed, tabs as blanks, trimmed.
    std::string
    statement_of(std::string line)
    {
      if (line.find('#') != std::string::npos)
        line.erase(line.find('#'));
      std::replace(line.begin(), line.end(), '\t', ' ');
      return trim(line);
    }


    bool
    is_include(const std::string &statement)
    {
      return statement == "include" || statement == "INCLUDE" ||
             starts_with(statement, "include ") || starts_with(statement, "INCLUDE ");
    }


    const std::size_t max_include_depth = 16;


    /// Append the lines of the parameter file `file` (named `label` in messages) to `expanded`,
    /// each `include FILE` line replaced by a comment and the lines of FILE, and the origin of
    /// every appended line to `sources`. `chain`: the files being read, outermost first (their
    /// canonical paths, for the cycle check). An included file (chain longer than one) must close
    /// the subsections it opens and no more.
    void
    expand_includes(const std::filesystem::path        &file,
                    const std::string                  &label,
                    const std::string                  &text,
                    std::vector<std::filesystem::path> &chain,
                    std::vector<std::string>           &chain_labels,
                    std::string                        &expanded,
                    std::vector<SceneSource>           &sources)
    {
      const bool                                                     included = chain.size() > 1;
      std::vector<std::pair<std::vector<std::string>, unsigned int>> open; // name path, line
      std::istringstream                                             in(text);
      std::string                                                    physical, logical;
      unsigned int number = 0, first = 0, physical_lines = 0;
      while (std::getline(in, physical))
        {
          ++number;
          if (const std::string why = not_text(physical); !why.empty())
            throw InputError::at(label, number, "", why);
          expanded += physical + "\n";
          sources.push_back({label, number});
          if (logical.empty() && physical_lines == 0)
            first = number;
          ++physical_lines;
          // Lines ending in a backslash continue on the next line (ParameterHandler joins them).
          std::string trimmed = trim(physical);
          if (!trimmed.empty() && trimmed.back() == '\\')
            {
              trimmed.pop_back();
              logical += trimmed;
              continue;
            }
          logical += trimmed;
          const std::string  statement = statement_of(logical);
          const unsigned int lines     = physical_lines;
          logical.clear();
          physical_lines = 0;

          if (is_include(statement))
            {
              if (lines > 1)
                throw InputError::at(label, first, "", "an 'include' must stand on one line");
              const std::string name = trim(statement.substr(std::strlen("include")));
              if (name.empty())
                throw InputError::at(label, first, "", "'include' needs a file name");
              const std::filesystem::path target =
                  std::filesystem::path(name).is_absolute()
                      ? std::filesystem::path(name)
                      : (file.parent_path() / name).lexically_normal();
              const std::string prefix =
                  "cannot open included file '" + name + "' (" + target.string() + "): ";
              std::error_code error;
              if (!std::filesystem::exists(target, error))
                throw InputError::at(label, first, "", prefix + "no such file");
              if (!std::filesystem::is_regular_file(target, error))
                throw InputError::at(label, first, "", prefix + "not a regular file");
              const std::filesystem::path canonical = std::filesystem::weakly_canonical(target);
              if (std::find(chain.begin(), chain.end(), canonical) != chain.end())
                throw InputError::at(label,
                                     first,
                                     "",
                                     "include cycle: " + join(chain_labels, " includes ") +
                                         " includes " + target.string());
              if (chain.size() >= max_include_depth)
                throw InputError::at(label,
                                     first,
                                     "",
                                     "includes nested more than " +
                                         std::to_string(max_include_depth) + " deep");
              std::ifstream      stream(target, std::ios::binary);
              std::ostringstream contents;
              contents << stream.rdbuf();
              if (!stream)
                throw InputError::at(label, first, "", prefix + "cannot read it");
              // The include line itself stays, as a comment.
              expanded.insert(expanded.size() - physical.size() - 1, "# ");
              chain.push_back(canonical);
              chain_labels.push_back(target.string());
              expand_includes(
                  target, target.string(), contents.str(), chain, chain_labels, expanded, sources);
              chain.pop_back();
              chain_labels.pop_back();
            }
          else if (included &&
                   (starts_with(statement, "subsection ") || starts_with(statement, "SUBSECTION ")))
            {
              std::vector<std::string> path =
                  open.empty() ? std::vector<std::string>{} : open.back().first;
              path.push_back(trim(statement.substr(std::strlen("subsection "))));
              open.emplace_back(path, first);
            }
          else if (included && (starts_with(statement, "end") || starts_with(statement, "END")))
            {
              if (open.empty())
                throw InputError::at(
                    label, first, "", "'end' closes a subsection this included file did not open");
              open.pop_back();
            }
        }
      if (!open.empty())
        throw InputError::at(label,
                             open.back().second,
                             join_parameter_path(open.back().first),
                             "subsection is not closed by 'end' in this included file");
    }
  } // namespace


  std::string
  join_parameter_path(const std::vector<std::string> &path)
  {
    return join(path, "/");
  }


  std::string
  ParameterInfo::unit() const
  {
    if (starts_with(documentation, "["))
      {
        const auto close = documentation.find("] ");
        if (close != std::string::npos)
          return documentation.substr(1, close - 1);
      }
    return "";
  }


  std::string
  ParameterInfo::description() const
  {
    const std::string unit_name = unit();
    return unit_name.empty() ? documentation : documentation.substr(unit_name.size() + 3);
  }


  ParameterCatalog::ParameterCatalog(const dealii::ParameterHandler &prm)
  {
    std::stringstream description;
    prm.print_parameters(description, dealii::ParameterHandler::JSON);
    boost::property_tree::ptree tree;
    boost::property_tree::read_json(description, tree);

    // A parameter node carries its value, default, pattern and documentation; anything else is a
    // subsection.
    const auto is_parameter = [](const boost::property_tree::ptree &node) {
      return node.get_child_optional("value") && node.get_child_optional("pattern_description") &&
             node.get_child_optional("default_value") && node.get_child_optional("documentation");
    };

    std::vector<std::string>                                       path;
    const std::function<void(const boost::property_tree::ptree &)> walk =
        [&](const boost::property_tree::ptree &section) {
          for (const auto &[name, node] : section)
            {
              path.push_back(name);
              if (is_parameter(node))
                {
                  index_of_entry[join_parameter_path(path)] = entries.size();
                  entries.push_back(ParameterInfo{path,
                                                  node.get<std::string>("value"),
                                                  node.get<std::string>("default_value"),
                                                  node.get<std::string>("pattern_description"),
                                                  node.get<std::string>("documentation")});
                }
              else
                {
                  subsections.push_back(path);
                  walk(node);
                }
              path.pop_back();
            }
        };
    walk(tree);
  }


  const ParameterInfo *
  ParameterCatalog::find(const std::vector<std::string> &path) const
  {
    const auto entry = index_of_entry.find(join_parameter_path(path));
    return entry == index_of_entry.end() ? nullptr : &entries[entry->second];
  }


  bool
  ParameterCatalog::is_subsection(const std::vector<std::string> &path) const
  {
    return std::find(subsections.begin(), subsections.end(), path) != subsections.end();
  }


  std::vector<std::string>
  ParameterCatalog::names_in(const std::vector<std::string> &subsection) const
  {
    std::vector<std::string> names;
    const auto               directly_inside = [&](const std::vector<std::string> &path) {
      return path.size() == subsection.size() + 1 &&
             std::equal(subsection.begin(), subsection.end(), path.begin());
    };
    for (const auto &entry : entries)
      if (directly_inside(entry.path))
        names.push_back(entry.path.back());
    for (const auto &path : subsections)
      if (directly_inside(path))
        names.push_back(path.back());
    return names;
  }


  JsonValue
  parameters_to_json(const dealii::ParameterHandler &prm)
  {
    // The pattern says how to read the value; a value that does not convert (which validation
    // rules out) stays a string rather than being lost.
    const auto typed_value = [](const ParameterInfo &info) {
      const std::string &value = info.value;
      try
        {
          std::size_t end = 0;
          if (starts_with(info.pattern_description, "[Integer"))
            {
              const long long number = std::stoll(value, &end);
              if (end == value.size())
                return JsonValue::integer(number);
            }
          else if (starts_with(info.pattern_description, "[Double"))
            {
              const double number = std::stod(value, &end);
              if (end == value.size())
                return JsonValue::number(number);
            }
          else if (starts_with(info.pattern_description, "[Bool"))
            {
              if (value == "true" || value == "false")
                return JsonValue::boolean(value == "true");
            }
        }
      catch (const std::exception &)
        {
        }
      return JsonValue::string(value);
    };

    JsonValue              scene = JsonValue::object();
    const ParameterCatalog catalog(prm);
    for (const ParameterInfo &info : catalog.parameters())
      {
        JsonValue *section = &scene;
        for (std::size_t i = 0; i + 1 < info.path.size(); ++i)
          {
            JsonValue &child = (*section)[info.path[i]];
            if (child.kind() == JsonValue::Kind::null)
              child = JsonValue::object();
            section = &child;
          }
        (*section)[info.path.back()] = typed_value(info);
      }
    return scene;
  }


  ParameterOverride
  ParameterOverride::parse(const std::string &argument)
  {
    const std::string usage  = "expected 'Section/Subsection/Name=value'";
    const auto        equals = argument.find('=');
    if (equals == std::string::npos)
      throw InputError::at("--set '" + argument + "'", 0, "", usage);

    ParameterOverride  parameter_override;
    std::istringstream key(argument.substr(0, equals));
    for (std::string component; std::getline(key, component, '/');)
      parameter_override.path.push_back(trim(component));
    const bool empty_component =
        std::any_of(parameter_override.path.begin(),
                    parameter_override.path.end(),
                    [](const std::string &component) { return component.empty(); });
    if (parameter_override.path.empty() || empty_component || argument[equals - 1] == '/')
      throw InputError::at("--set '" + argument + "'", 0, "", usage);

    parameter_override.value = trim(argument.substr(equals + 1));
    if (const std::string why = not_text(argument); !why.empty())
      throw InputError::at("--set", 0, join_parameter_path(parameter_override.path), why);
    return parameter_override;
  }


  /// What each line of a .prm file does, read the way ParameterHandler::scan_line() reads it. The
  /// ParameterHandler stays the authority on what is valid; the index only supplies what its
  /// exceptions leave out: the subsection a line is in, and where an entry or subsection was set.
  class SceneLineIndex
  {
  public:
    struct Line
    {
      enum class Kind
      {
        blank,
        subsection,
        end,
        set,
        include,
        other
      };
      Kind                     kind = Kind::blank;
      std::vector<std::string> enclosing; ///< subsections the line is in
      std::string              name;      ///< subsection or entry name
      std::string              value;     ///< entry value
      bool                     has_equals = false;
      std::string              text; ///< the line without comment
    };

    explicit SceneLineIndex(const std::string &contents)
    {
      std::istringstream       in(contents);
      std::string              physical_line, logical_line;
      unsigned int             number = 0, logical_number = 0;
      std::vector<std::string> stack;
      bool                     continued = false;

      while (std::getline(in, physical_line))
        {
          ++number;
          if (!continued)
            logical_number = number;
          physical_line = trim(physical_line);
          // deal.II joins lines ending in a backslash and reports the first line's number.
          if (!physical_line.empty() && physical_line.back() == '\\')
            {
              physical_line.pop_back();
              logical_line += physical_line;
              continued = true;
              continue;
            }
          logical_line += physical_line;
          continued = false;
          scan(logical_line, logical_number, stack);
          logical_line.clear();
        }
      if (continued)
        scan(logical_line, logical_number, stack);
    }

    const Line *
    line(const unsigned int number) const
    {
      const auto entry = lines.find(number);
      return entry == lines.end() ? nullptr : &entry->second;
    }

    /// The last line that sets the parameter at `path`, or 0.
    unsigned int
    line_of(const std::vector<std::string> &path) const
    {
      const auto entry = last_set.find(join_parameter_path(path));
      return entry == last_set.end() ? 0 : entry->second;
    }

    /// Subsections still open at the end of the file, outermost first, with their lines.
    const std::vector<std::pair<std::vector<std::string>, unsigned int>> &
    unclosed_subsections() const
    {
      return open_at_end;
    }

  private:
    void
    scan(std::string text, const unsigned int number, std::vector<std::string> &stack)
    {
      if (text.find('#') != std::string::npos)
        text.erase(text.find('#'));
      std::replace(text.begin(), text.end(), '\t', ' ');
      text = trim(text);

      Line line;
      line.enclosing = stack;
      line.text      = text;
      if (text.empty())
        return;
      if (starts_with(text, "subsection ") || starts_with(text, "SUBSECTION "))
        {
          line.kind = Line::Kind::subsection;
          line.name = trim(text.substr(std::strlen("subsection ")));
          stack.push_back(line.name);
          open_at_end.emplace_back(stack, number);
        }
      else if (starts_with(text, "end") || starts_with(text, "END"))
        {
          line.kind = Line::Kind::end;
          if (!stack.empty())
            {
              stack.pop_back();
              open_at_end.pop_back();
            }
        }
      else if (starts_with(text, "set ") || starts_with(text, "SET "))
        {
          line.kind                = Line::Kind::set;
          const std::string rest   = text.substr(std::strlen("set "));
          const auto        equals = rest.find('=');
          line.has_equals          = equals != std::string::npos;
          line.name                = trim(rest.substr(0, equals));
          if (line.has_equals)
            {
              line.value                    = trim(rest.substr(equals + 1));
              std::vector<std::string> path = stack;
              path.push_back(line.name);
              last_set[join_parameter_path(path)] = number;
            }
        }
      else if (starts_with(text, "include ") || starts_with(text, "INCLUDE "))
        {
          line.kind = Line::Kind::include;
          line.name = trim(text.substr(std::strlen("include ")));
        }
      else
        line.kind = Line::Kind::other;
      lines[number] = std::move(line);
    }

    std::map<unsigned int, Line>                                   lines;
    std::map<std::string, unsigned int>                            last_set;
    std::vector<std::pair<std::vector<std::string>, unsigned int>> open_at_end;
  };


  Scene::Scene(std::filesystem::path file, std::vector<ParameterOverride> overrides)
      : scene_file(std::move(file))
      , file_label(scene_file.string())
      , overrides(std::move(overrides))
  {
    std::error_code error;
    if (!std::filesystem::exists(scene_file, error))
      throw InputError::at(file_label, 0, "", "cannot open scene file: no such file");
    if (!std::filesystem::is_regular_file(scene_file, error))
      throw InputError::at(file_label, 0, "", "cannot open scene file: not a regular file");

    std::ifstream      in(scene_file, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    if (!in)
      throw InputError::at(file_label, 0, "", "cannot read scene file");
    contents = text.str();

    if (is_json())
      {
        std::istringstream lines(contents);
        std::string        line;
        for (unsigned int number = 1; std::getline(lines, line); ++number)
          if (const std::string why = not_text(line); !why.empty())
            throw InputError::at(file_label, number, "", why);
      }
    else
      {
        std::string                        expanded;
        std::vector<std::filesystem::path> chain{std::filesystem::weakly_canonical(scene_file)};
        std::vector<std::string>           chain_labels{file_label};
        expand_includes(scene_file, file_label, contents, chain, chain_labels, expanded, sources);
        contents   = std::move(expanded);
        line_index = std::make_unique<SceneLineIndex>(contents);
      }
  }


  Scene::~Scene() = default;


  SceneSource
  Scene::source_of(const unsigned int line) const
  {
    if (line == 0 || line > sources.size())
      return {file_label, line};
    return sources[line - 1];
  }


  bool
  Scene::is_json() const
  {
    return scene_file.extension() == ".json";
  }


  std::string
  Scene::case_name(const std::vector<std::string> &registered_cases) const
  {
    dealii::ParameterHandler prm;
    prm.declare_entry("Case", "", dealii::Patterns::Anything());
    read_file(prm, /*skip_undefined=*/true);
    apply_overrides(prm, /*only_case=*/true);

    const std::string name = prm.get("Case");
    const std::string registered =
        "registered cases: " + (registered_cases.empty() ? "none" : join(registered_cases, ", "));
    const auto [where, line] = origin_of({"Case"});

    if (name.empty())
      throw InputError::at(file_label,
                           0,
                           "Case",
                           "missing: the scene must name its case with 'set Case = <name>' (" +
                               registered + ")");
    if (std::find(registered_cases.begin(), registered_cases.end(), name) == registered_cases.end())
      throw InputError::at(where, line, "Case", "unknown case '" + name + "' (" + registered + ")");
    return name;
  }


  std::pair<std::string, unsigned int>
  Scene::origin_of(const std::vector<std::string> &path) const
  {
    const bool from_command_line =
        std::any_of(overrides.begin(), overrides.end(), [&](const ParameterOverride &o) {
          return o.path == path;
        });
    if (from_command_line)
      return {"--set", 0};
    // The file and line the entry was read from: an included fragment's, not the including one's.
    const SceneSource at = source_of(line_index ? line_index->line_of(path) : 0);
    return {at.file, at.line};
  }


  std::optional<bool>
  Scene::sets(const std::vector<std::string> &path) const
  {
    if (origin_of(path).second > 0 || std::any_of(overrides.begin(),
                                                  overrides.end(),
                                                  [&](const auto &o) { return o.path == path; }))
      return true;
    if (!line_index)
      return std::nullopt;
    return false;
  }


  void
  Scene::declare_case_parameter(dealii::ParameterHandler       &prm,
                                const std::vector<std::string> &registered_cases,
                                const std::string              &default_case)
  {
    prm.declare_entry("Case",
                      default_case,
                      dealii::Patterns::Selection(join(registered_cases, "|")),
                      "The virtual experiment this scene describes; it decides which further "
                      "parameters the scene can set.");
  }


  void
  Scene::parse(dealii::ParameterHandler &prm) const
  {
    read_file(prm, /*skip_undefined=*/false);
    apply_overrides(prm, /*only_case=*/false);
    validate(prm);
  }


  void
  Scene::read_file(dealii::ParameterHandler &prm, const bool skip_undefined) const
  {
    if (is_json())
      read_json_file(prm, skip_undefined);
    else
      read_prm_file(prm, skip_undefined);
  }


  void
  Scene::read_prm_file(dealii::ParameterHandler &prm, const bool skip_undefined) const
  {
    std::istringstream in(contents);
    try
      {
        prm.parse_input(in, file_label, "", skip_undefined);
        return;
      }
    catch (const dealii::ExceptionBase &exception)
      {
        // deal.II's messages span several lines and leave out the subsection; rebuild a one-line
        // message from the exception's type and line number, and the line index.
        std::ostringstream info;
        exception.print_info(info);
        const std::string text = info.str();

        unsigned int line_number = 0;
        std::smatch  match;
        if (std::regex_search(text, match, std::regex("Line <([0-9]+)>")))
          line_number = static_cast<unsigned int>(std::stoul(match[1]));
        const SceneLineIndex::Line *line   = line_index->line(line_number);
        const SceneSource           source = source_of(line_number);

        std::vector<std::string> path;
        if (line != nullptr)
          {
            path = line->enclosing;
            // The line names a subsection or parameter, unless it is an include or a 'set'
            // without '=' (whose "name" is the whole rest of the line).
            const bool names_something =
                line->kind == SceneLineIndex::Line::Kind::subsection ||
                (line->kind == SceneLineIndex::Line::Kind::set && line->has_equals);
            if (names_something)
              path.push_back(line->name);
          }
        const std::string parameter = join_parameter_path(path);

        using Kind = SceneLineIndex::Line::Kind;
        if (dynamic_cast<const dealii::ParameterHandler::ExcInvalidEntryForPattern *>(&exception) !=
                nullptr &&
            line != nullptr)
          {
            const ParameterCatalog catalog(prm);
            const ParameterInfo   *declared = catalog.find(path);
            throw InputError::at(source.file,
                                 source.line,
                                 parameter,
                                 pattern_mismatch(line->value,
                                                  declared != nullptr
                                                      ? declared->pattern_description
                                                      : "its pattern"));
          }

        if (dynamic_cast<const dealii::ParameterHandler::ExcNoSubsection *>(&exception) !=
                nullptr &&
            line != nullptr)
          throw InputError::at(source.file,
                               source.line,
                               parameter,
                               unknown_parameter_reason(ParameterCatalog(prm), path, "subsection"));

        if (dynamic_cast<const dealii::ParameterHandler::ExcUnbalancedSubsections *>(&exception) !=
            nullptr)
          {
            const auto &unclosed = line_index->unclosed_subsections();
            if (!unclosed.empty())
              {
                const SceneSource opened = source_of(unclosed.back().second);
                throw InputError::at(opened.file,
                                     opened.line,
                                     join_parameter_path(unclosed.back().first),
                                     "subsection is not closed by 'end'");
              }
            throw InputError::at(file_label, 0, "", "unequal numbers of 'subsection' and 'end'");
          }

        if (dynamic_cast<const dealii::ParameterHandler::ExcCannotOpenIncludeStatementFile *>(
                &exception) != nullptr &&
            line != nullptr)
          throw InputError::at(
              source.file, source.line, "", "cannot open included file '" + line->name + "'");

        if (dynamic_cast<const dealii::ParameterHandler::ExcCannotParseLine *>(&exception) !=
                nullptr &&
            line != nullptr)
          switch (line->kind)
            {
              case Kind::set:
                if (line->has_equals)
                  throw InputError::at(
                      source.file,
                      source.line,
                      parameter,
                      unknown_parameter_reason(ParameterCatalog(prm), path, "parameter"));
                throw InputError::at(source.file,
                                     source.line,
                                     parameter,
                                     "'" + line->text + "' needs the form 'set NAME = VALUE'");
              case Kind::end:
                throw InputError::at(source.file,
                                     source.line,
                                     "",
                                     line->enclosing.empty()
                                         ? "'end' without a matching 'subsection'"
                                         : "unexpected text after 'end': '" + line->text + "'");
              case Kind::include:
                throw InputError::at(source.file, source.line, "", "'include' needs a file name");
              default:
                throw InputError::at(source.file,
                                     source.line,
                                     join_parameter_path(line->enclosing),
                                     "cannot parse '" + line->text +
                                         "': expected 'set NAME = VALUE', 'subsection NAME', "
                                         "'end' or 'include FILE'");
            }

        // Anything else (an action attached to a parameter that threw, a future deal.II message):
        // keep deal.II's own words, folded onto one line.
        throw InputError::at(source.file, source.line, parameter, trim(text));
      }
  }


  void
  Scene::read_json_file(dealii::ParameterHandler &prm, const bool skip_undefined) const
  {
    // deal.II 9.4's parse_input_from_json() drops '_' from parameter names ("Number_of steps"
    // becomes "Number steps") and reports errors without their subsection, so the JSON tree is read
    // with boost (as deal.II does) and applied entry by entry through ParameterHandler::set(),
    // which checks every value against its pattern.
    boost::property_tree::ptree tree;
    try
      {
        std::istringstream in(contents);
        boost::property_tree::read_json(in, tree);
      }
    catch (const boost::property_tree::json_parser_error &error)
      {
        throw InputError::at(file_label,
                             static_cast<unsigned int>(error.line()),
                             "",
                             "malformed JSON: " + error.message());
      }

    const ParameterCatalog catalog(prm);

    // A parameter's value is a JSON scalar, an array of scalars (a deal.II list "a, b, c"), or,
    // as written by print_parameters(JSON), an object with a "value" member.
    const auto value_text = [&](const boost::property_tree::ptree &node,
                                const std::vector<std::string>    &path) {
      if (node.empty())
        return node.data();
      if (const auto value = node.get_child_optional("value"); value && value->empty())
        return value->data();
      std::vector<std::string> items;
      for (const auto &[key, item] : node)
        {
          if (!key.empty() || !item.empty())
            throw InputError::at(file_label,
                                 0,
                                 join_parameter_path(path),
                                 "a parameter's value must be a string, number, boolean or a "
                                 "list of these");
          items.push_back(item.data());
        }
      return join(items, ", ");
    };

    std::vector<std::string>                                       path;
    const std::function<void(const boost::property_tree::ptree &)> apply =
        [&](const boost::property_tree::ptree &section) {
          for (const auto &[key, node] : section)
            {
              if (key.empty())
                throw InputError::at(file_label,
                                     0,
                                     join_parameter_path(path),
                                     "expected an object of parameters and subsections, found "
                                     "an array");
              path.push_back(key);
              if (catalog.find(path) != nullptr)
                set_parameter(prm, catalog, path, value_text(node, path), file_label, 0);
              else if (catalog.is_subsection(path))
                {
                  if (node.empty())
                    throw InputError::at(file_label,
                                         0,
                                         join_parameter_path(path),
                                         "is a subsection: expected an object, found '" +
                                             node.data() + "'");
                  apply(node);
                }
              else if (!skip_undefined)
                throw InputError::at(file_label,
                                     0,
                                     join_parameter_path(path),
                                     unknown_parameter_reason(
                                         catalog, path, node.empty() ? "parameter" : "subsection"));
              path.pop_back();
            }
        };
    if (tree.empty() && !tree.data().empty())
      throw InputError::at(file_label, 0, "", "malformed JSON: expected an object");
    apply(tree);
  }


  void
  Scene::apply_overrides(dealii::ParameterHandler &prm, const bool only_case) const
  {
    const ParameterCatalog catalog(prm);
    for (const ParameterOverride &parameter_override : overrides)
      if (!only_case || parameter_override.path == std::vector<std::string>{"Case"})
        set_parameter(prm, catalog, parameter_override.path, parameter_override.value, "--set", 0);
  }


  void
  Scene::validate(const dealii::ParameterHandler &prm) const
  {
    // ParameterHandler::parse_input() does not check values containing '{' (its syntax for
    // parameter loops), so every resolved value is checked against its pattern once more.
    const ParameterCatalog catalog(prm);
    for (const ParameterInfo &info : catalog.parameters())
      {
        std::unique_ptr<dealii::Patterns::PatternBase> pattern;
        try
          {
            pattern = dealii::Patterns::pattern_factory(info.pattern_description);
          }
        catch (const std::exception &)
          {
            continue;
          }
        const SceneSource set_at = source_of(line_index ? line_index->line_of(info.path) : 0);
        if (pattern && !pattern->match(info.value))
          throw InputError::at(set_at.file,
                               set_at.line,
                               join_parameter_path(info.path),
                               pattern_mismatch(info.value, info.pattern_description));
        if (const auto number = out_of_range_number(info.value))
          throw InputError::at(origin_of(info.path).first,
                               origin_of(info.path).second,
                               join_parameter_path(info.path),
                               "'" + *number +
                                   "' is outside the range of a double (magnitudes from 2.2e-308 "
                                   "to 1.8e308, or 0)");
      }
  }
} // namespace cellmech
