#include "cases/common/sweep.h"

#include "cases/common/command_line_options.h"
#include "cases/common/errors.h"
#include "cases/common/experiment.h"
#include "cases/common/json.h"
#include "cases/common/plotting.h"
#include "cases/common/scene.h"
#include "cases/common/scene_units.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/utilities.h>

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

extern char **environ;

namespace cellmech
{
  namespace
  {
    /// "a | b | c" -> {"a", "b", "c"}; empty items are kept so that the caller can reject them.
    std::vector<std::string>
    split(const std::string &text, const char separator)
    {
      std::vector<std::string> items;
      std::size_t              start = 0;
      while (true)
        {
          const auto end = text.find(separator, start);
          items.push_back(dealii::Utilities::trim(text.substr(start, end - start)));
          if (end == std::string::npos)
            return items;
          start = end + 1;
        }
    }

    /// "y vs x" -> {y, x}.
    std::optional<std::pair<std::string, std::string>>
    split_vs(const std::string &text)
    {
      const auto at = text.find(" vs ");
      if (at == std::string::npos)
        return std::nullopt;
      const std::string y = dealii::Utilities::trim(text.substr(0, at)),
                        x = dealii::Utilities::trim(text.substr(at + 4));
      if (y.empty() || x.empty())
        return std::nullopt;
      return std::make_pair(y, x);
    }

    /// Folder-name characters only: letters, digits, '.', '-', '+'; anything else becomes '_'.
    std::string
    file_name_safe(const std::string &text)
    {
      std::string out;
      for (const char c : text)
        {
          const bool keep =
              std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+';
          out += keep ? c : '_';
        }
      return out;
    }

    /// The default folder-name label of a parameter: its last name, lower case, blanks as '_'.
    std::string
    default_label(const std::string &path)
    {
      const auto  slash = path.rfind('/');
      std::string name  = path.substr(slash == std::string::npos ? 0 : slash + 1);
      for (char &c : name)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      return file_name_safe(name);
    }

    std::string
    csv_field(const std::string &text)
    {
      if (text.find_first_of(",\"\n") == std::string::npos)
        return text;
      std::string quoted = "\"";
      for (const char c : text)
        quoted += (c == '"') ? std::string("\"\"") : std::string(1, c);
      return quoted + "\"";
    }


    struct SweepOptions
    {
      std::filesystem::path                file;
      std::optional<std::filesystem::path> output;
      unsigned int                         jobs    = 1;
      unsigned int                         threads = 0; ///< per run; 0: cores / jobs
    };


    SweepOptions
    parse_sweep_options(const std::vector<std::string> &arguments)
    {
      SweepOptions               options;
      std::optional<std::string> file;
      OptionReader               reader(arguments);
      while (reader.next())
        {
          const std::string &argument = reader.argument();
          const std::string &name     = reader.name();
          const auto         value    = [&]() { return reader.value(); };
          if (name == "--jobs")
            options.jobs = parse_positive_count("--jobs", value());
          else if (name == "--threads")
            options.threads = parse_positive_count("--threads", value());
          else if (name == "--output")
            options.output = value();
          else if (!argument.empty() && argument[0] == '-')
            throw InputError("sweep: unknown option '" + argument + "'; try 'cellmech help'");
          else if (file)
            throw InputError("sweep: unexpected argument '" + argument +
                             "' (one sweep file); try 'cellmech help'");
          else
            file = argument;
        }
      if (!file)
        throw InputError("sweep: missing the sweep file; try 'cellmech help'");
      options.file = *file;
      return options;
    }


    /// Read the scene with a run's overrides through every check `cellmech run` makes before it
    /// starts (both passes and the case's own parse_parameters), so that a bad value stops the
    /// sweep before anything runs.
    void
    check_run_input(const SweepFile &sweep, const SweepRun &run)
    {
      std::vector<ParameterOverride> overrides;
      for (const auto &[path, value] : run.overrides)
        overrides.push_back(ParameterOverride::parse(path + "=" + value));
      try
        {
          const Scene              scene(sweep.scene, overrides);
          std::vector<std::string> cases;
          for (const auto &entry : ExperimentRegistry::instance().entries())
            cases.push_back(entry.first);
          const std::string           case_name  = scene.case_name(cases);
          std::unique_ptr<Experiment> experiment = ExperimentRegistry::instance().create(case_name);
          dealii::ParameterHandler    prm;
          Scene::declare_case_parameter(prm, cases, case_name);
          declare_scene_units(prm);
          experiment->declare_parameters(prm);
          scene.parse(prm);
          resolve_scene_units(prm, scene);
          try
            {
              experiment->parse_parameters(prm);
            }
          catch (const InputError &error)
            {
              throw InputError::at(sweep.scene.string(), 0, "", error.what());
            }
        }
      catch (const InputError &error)
        {
          throw InputError::at(
              sweep.file.string(), 0, "", "run '" + run.name + "': " + error.what());
        }
    }


    enum class RunStatus
    {
      pending,
      done,
      reused,
      failed
    };

    struct RunRecord
    {
      RunStatus   status    = RunStatus::pending;
      int         exit_code = 0;
      double      seconds   = 0;
      double      started = 0, finished = 0; ///< seconds since the sweep began
      std::string reason;
    };

    /// The last non-empty line of a run's log: the one-line error of a failed run.
    std::string
    last_line(const std::filesystem::path &log)
    {
      std::ifstream in(log);
      std::string   line, last;
      while (std::getline(in, line))
        if (!dealii::Utilities::trim(line).empty())
          last = dealii::Utilities::trim(line);
      return last;
    }

    /// The path of the running program, to start the runs with the same cases linked in.
    std::filesystem::path
    own_executable()
    {
      std::error_code             error;
      const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
      if (error)
        throw RunFailure("sweep: cannot find the program's own executable (/proc/self/exe): " +
                         error.message());
      return self;
    }

    /// Start `program args...` with stdout and stderr into `log`; returns the child's pid.
    pid_t
    spawn(const std::filesystem::path    &program,
          const std::vector<std::string> &args,
          const std::filesystem::path    &log)
    {
      std::vector<std::string> argv_storage{program.string()};
      argv_storage.insert(argv_storage.end(), args.begin(), args.end());
      std::vector<char *> argv;
      for (std::string &a : argv_storage)
        argv.push_back(a.data());
      argv.push_back(nullptr);

      posix_spawn_file_actions_t actions;
      posix_spawn_file_actions_init(&actions);
      posix_spawn_file_actions_addopen(
          &actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
      posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
      pid_t     pid = 0;
      const int status =
          posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
      posix_spawn_file_actions_destroy(&actions);
      if (status != 0)
        throw RunFailure("sweep: cannot start " + program.string() + ": " + std::strerror(status));
      return pid;
    }


    /// A run's results from its summary.json: name -> value as written (numbers verbatim).
    std::map<std::string, std::string>
    read_results(const std::filesystem::path &summary, double &wall_seconds)
    {
      std::map<std::string, std::string> results;
      boost::property_tree::ptree        tree;
      try
        {
          boost::property_tree::read_json(summary.string(), tree);
        }
      catch (const boost::property_tree::json_parser_error &error)
        {
          throw RunFailure("sweep: cannot read " + summary.string() + ": " + error.what());
        }
      wall_seconds = tree.get<double>("wall_seconds", 0.0);
      if (const auto node = tree.get_child_optional("results"))
        for (const auto &[name, value] : *node)
          if (value.empty()) // a plain value, not a nested object
            {
              const std::string text = value.get_value<std::string>();
              results[name]          = text == "null" ? "" : text;
            }
      return results;
    }


    /// The plot script, written next to the results so that it can be run again by hand:
    /// `/usr/bin/python3 plot_sweep.py DIR`. It reads sweep_results.csv and sweep_plots.json.
    const char *const plot_script = R"PY(#!/usr/bin/python3
# Overlaid plots of a cellmech sweep; written by `cellmech sweep`. Usage: plot_sweep.py SWEEP_DIR
import csv, json, os, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

folder = sys.argv[1]
spec = json.load(open(os.path.join(folder, "sweep_plots.json")))
rows = [r for r in csv.DictReader(open(os.path.join(folder, "sweep_results.csv")))
        if r["status"] in ("done", "reused")]

def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None

for plot in spec["plots"]:
    x_name, y_name = plot["x"], plot["y"]
    others = [p for p in spec["parameters"] if p != x_name]
    series = {}
    for r in rows:
        x, y = number(r.get(x_name)), number(r.get(y_name))
        if x is None or y is None:
            continue
        key = ", ".join("%s = %s" % (spec["labels"][p], r[p]) for p in others)
        series.setdefault(key, []).append((x, y))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for key, points in sorted(series.items()):
        points.sort()
        ax.plot([p[0] for p in points], [p[1] for p in points], "o-", label=key or None)
    ax.set_xlabel(x_name)
    ax.set_ylabel(y_name)
    if any(series):
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, plot["file"]), dpi=150)
    plt.close(fig)

for curve in spec["curves"]:
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for r in rows:
        path = os.path.join(folder, r["run"], curve["csv"])
        if not os.path.exists(path):
            continue
        xs, ys = [], []
        for row in csv.DictReader(open(path)):
            x, y = number(row.get(curve["x"])), number(row.get(curve["y"]))
            if x is not None and y is not None:
                xs.append(x)
                ys.append(y)
        ax.plot(xs, ys, "-", label=r["run"])
    ax.set_xlabel(curve["x"])
    ax.set_ylabel(curve["y"])
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, curve["file"]), dpi=150)
    plt.close(fig)
)PY";


    /// Write `text` to `path` through a temporary file and a rename.
    void
    write_atomically(const std::filesystem::path &path, const std::string &text)
    {
      const std::filesystem::path temporary = path.string() + ".tmp";
      {
        std::ofstream out(temporary);
        out << text;
        if (!out)
          throw RunFailure("sweep: cannot write " + temporary.string());
      }
      std::filesystem::rename(temporary, path);
    }
  } // namespace


  SweepFile
  SweepFile::read(const std::filesystem::path &file)
  {
    const std::string label = file.string();
    std::ifstream     in(file);
    if (!std::filesystem::is_regular_file(file) || !in)
      throw InputError::at(label, 0, "", "cannot open sweep file");

    SweepFile sweep;
    sweep.file = file;
    std::optional<std::string>         scene, combine;
    std::map<std::string, std::string> names;
    std::map<std::string, unsigned>    name_lines;
    std::string                        text;
    unsigned int                       line = 0;
    const auto                         fail = [&](const std::string &reason) {
      return InputError::at(label, line, "", reason);
    };

    while (std::getline(in, text))
      {
        ++line;
        const std::string statement = dealii::Utilities::trim(text.substr(0, text.find('#')));
        if (statement.empty())
          continue;
        const auto equals = statement.find('=');
        if (equals == std::string::npos)
          throw fail("cannot parse '" + statement + "': expected 'KEYWORD [PARAMETER] = VALUE'");
        const std::string left    = dealii::Utilities::trim(statement.substr(0, equals));
        const std::string value   = dealii::Utilities::trim(statement.substr(equals + 1));
        const auto        blank   = left.find_first_of(" \t");
        const std::string keyword = left.substr(0, blank);
        const std::string path =
            blank == std::string::npos ? "" : dealii::Utilities::trim(left.substr(blank + 1));
        static const std::set<std::string> keywords{
            "scene", "combine", "vary", "set", "name", "plot", "curve"};
        if (keywords.count(keyword) == 0)
          throw fail("unknown keyword '" + keyword +
                     "' (known: scene, combine, vary, set, name, plot, curve)");
        const bool takes_path = keyword == "vary" || keyword == "set" || keyword == "name";
        if (takes_path && path.empty())
          throw fail("'" + keyword + "' needs a parameter: '" + keyword + " Section/Name = VALUE'");
        if (!takes_path && !path.empty())
          throw fail("cannot parse '" + statement + "'");
        if (value.empty())
          throw fail("'" + left + "' has no value");

        if (keyword == "scene")
          {
            if (scene)
              throw fail("a second 'scene' (one scene per sweep)");
            scene = value;
          }
        else if (keyword == "combine")
          {
            if (value != "product" && value != "zip")
              throw fail("combine: expected 'product' or 'zip', got '" + value + "'");
            combine = value;
          }
        else if (keyword == "vary")
          {
            for (const auto &axis : sweep.axes)
              if (axis.path == path)
                throw fail("'" + path + "' is varied twice (first on line " +
                           std::to_string(axis.line) + ")");
            Axis axis{path, default_label(path), split(value, '|'), line};
            for (const std::string &v : axis.values)
              {
                if (v.empty())
                  throw fail("vary " + path + ": an empty value in '" + value + "'");
              }
            sweep.axes.push_back(axis);
          }
        else if (keyword == "set")
          sweep.fixed.emplace_back(path, value);
        else if (keyword == "name")
          {
            if (file_name_safe(value) != value)
              throw fail("name " + path + ": '" + value +
                         "' is not a folder-name label (letters, digits, '.', '-', '+')");
            names[path]      = value;
            name_lines[path] = line;
          }
        else if (keyword == "plot")
          {
            const auto yx = split_vs(value);
            if (!yx)
              throw fail("plot: expected 'RESULT vs Section/Parameter', got '" + value + "'");
            sweep.plots.push_back(Plot{yx->first, yx->second});
          }
        else if (keyword == "curve")
          {
            const auto colon = value.find(':');
            const auto yx =
                colon == std::string::npos ? std::nullopt : split_vs(value.substr(colon + 1));
            if (!yx || dealii::Utilities::trim(value.substr(0, colon)).empty())
              throw fail("curve: expected 'FILE.csv: YCOLUMN vs XCOLUMN', got '" + value + "'");
            sweep.curves.push_back(
                Curve{dealii::Utilities::trim(value.substr(0, colon)), yx->first, yx->second});
          }
        else
          throw fail("unknown keyword '" + keyword +
                     "' (known: scene, combine, vary, set, name, plot, curve)");
      }

    line = 0;
    if (!scene)
      throw fail("no 'scene = FILE' line");
    if (sweep.axes.empty())
      throw fail("no 'vary Section/Name = a | b | ...' line");
    sweep.zip = combine && *combine == "zip";
    // A value twice in one list repeats runs of a product; zipped lists may repeat values (an
    // l_max paired with two bending stiffnesses), the combinations must differ (folder check).
    if (!sweep.zip)
      for (const Axis &axis : sweep.axes)
        {
          std::set<std::string> seen;
          for (const std::string &v : axis.values)
            if (!seen.insert(v).second)
              throw InputError::at(label,
                                   axis.line,
                                   "",
                                   "vary " + axis.path + ": the value '" + v + "' appears twice");
        }
    sweep.scene = std::filesystem::path(*scene).is_absolute()
                      ? std::filesystem::path(*scene)
                      : (file.parent_path() / *scene).lexically_normal();
    for (const auto &[path, value] : names)
      {
        auto axis = std::find_if(
            sweep.axes.begin(), sweep.axes.end(), [&](const Axis &a) { return a.path == path; });
        line = name_lines[path];
        if (axis == sweep.axes.end())
          throw fail("name " + path + ": not a varied parameter");
        axis->label = value;
      }
    for (const auto &[path, value] : sweep.fixed)
      if (std::any_of(
              sweep.axes.begin(), sweep.axes.end(), [&](const Axis &a) { return a.path == path; }))
        throw InputError::at(label, 0, "", "'" + path + "' is both set and varied");
    for (const Plot &plot : sweep.plots)
      if (std::none_of(sweep.axes.begin(), sweep.axes.end(), [&](const Axis &a) {
            return a.path == plot.parameter;
          }))
        throw InputError::at(
            label, 0, "", "plot: '" + plot.parameter + "' is not a varied parameter");
    return sweep;
  }


  std::vector<SweepRun>
  expand_sweep(const SweepFile &sweep)
  {
    std::size_t count = sweep.zip ? sweep.axes.front().values.size() : 1;
    for (const auto &axis : sweep.axes)
      {
        if (sweep.zip && axis.values.size() != count)
          throw InputError::at(sweep.file.string(),
                               axis.line,
                               "",
                               "combine = zip needs lists of equal length: " + axis.path + " has " +
                                   std::to_string(axis.values.size()) + " values, " +
                                   sweep.axes.front().path + " has " + std::to_string(count));
        if (!sweep.zip)
          count *= axis.values.size();
      }

    std::vector<SweepRun>              runs;
    std::map<std::string, std::size_t> by_name;
    for (std::size_t r = 0; r < count; ++r)
      {
        SweepRun run;
        run.overrides    = sweep.fixed;
        std::size_t rest = r;
        run.values.resize(sweep.axes.size());
        for (std::size_t a = sweep.axes.size(); a-- > 0;)
          {
            const auto       &values = sweep.axes[a].values;
            const std::size_t k      = sweep.zip ? r : rest % values.size();
            rest /= sweep.zip ? 1 : values.size();
            run.values[a] = values[k];
          }
        for (std::size_t a = 0; a < sweep.axes.size(); ++a)
          {
            run.overrides.emplace_back(sweep.axes[a].path, run.values[a]);
            run.name += (a ? "__" : "") + sweep.axes[a].label + "_" + file_name_safe(run.values[a]);
          }
        if (const auto it = by_name.find(run.name); it != by_name.end())
          throw InputError::at(sweep.file.string(),
                               0,
                               "",
                               "runs " + std::to_string(it->second + 1) + " and " +
                                   std::to_string(r + 1) + " would share the folder '" + run.name +
                                   "' (values that differ only in characters a folder name "
                                   "cannot hold)");
        by_name[run.name] = r;
        runs.push_back(std::move(run));
      }
    return runs;
  }


  int
  sweep_command(const std::vector<std::string> &arguments)
  {
    const SweepOptions          options = parse_sweep_options(arguments);
    const SweepFile             sweep   = SweepFile::read(options.file);
    const std::vector<SweepRun> runs    = expand_sweep(sweep);
    for (const SweepRun &run : runs)
      check_run_input(sweep, run);

    const std::filesystem::path output =
        options.output ? *options.output
                       : std::filesystem::path("results") / "sweeps" / options.file.stem();
    {
      std::error_code error;
      std::filesystem::create_directories(output, error);
      if (error || !std::filesystem::is_directory(output))
        throw InputError::at(output.string(),
                             0,
                             "",
                             "cannot create output folder: " +
                                 (error ? error.message() : std::string("not a directory")));
    }

    const unsigned int cores = std::max(1u, std::thread::hardware_concurrency());
    const unsigned int threads =
        options.threads ? options.threads : std::max(1u, cores / options.jobs);
    const std::filesystem::path self = own_executable();

    const auto sweep_start = std::chrono::steady_clock::now();
    const auto since_start = [&](const std::chrono::steady_clock::time_point t) {
      return std::chrono::duration<double>(t - sweep_start).count();
    };
    std::vector<RunRecord> records(runs.size());
    std::size_t            finished = 0;
    const auto             report   = [&](const std::size_t r) {
      ++finished;
      const RunRecord &record = records[r];
      std::cout << "[" << finished << "/" << runs.size() << "] " << runs[r].name << ": ";
      if (record.status == RunStatus::reused)
        std::cout << "finished earlier, skipped";
      else if (record.status == RunStatus::done)
        std::cout << "done in " << std::fixed << std::setprecision(1) << record.seconds << " s";
      else
        std::cout << "FAILED (" << record.reason
                  << "), log: " << (output / runs[r].name / "run.log").string();
      std::cout << std::defaultfloat << std::endl;
    };

    std::map<pid_t, std::pair<std::size_t, std::chrono::steady_clock::time_point>> running;
    std::size_t                                                                    next = 0;
    while (next < runs.size() || !running.empty())
      {
        while (next < runs.size() && running.size() < options.jobs)
          {
            const std::size_t           r      = next++;
            const std::filesystem::path folder = output / runs[r].name;
            if (std::filesystem::exists(folder / "summary.json"))
              {
                records[r].status = RunStatus::reused;
                report(r);
                continue;
              }
            std::filesystem::create_directories(folder);
            std::vector<std::string> args{"run", sweep.scene.string()};
            for (const auto &[path, value] : runs[r].overrides)
              {
                args.push_back("--set");
                args.push_back(path + "=" + value);
              }
            args.insert(
                args.end(),
                {"--output", folder.string(), "--threads", std::to_string(threads), "--quiet"});
            const auto start                               = std::chrono::steady_clock::now();
            records[r].started                             = since_start(start);
            running[spawn(self, args, folder / "run.log")] = {r, start};
          }
        if (running.empty())
          continue;

        int         status = 0;
        const pid_t pid    = waitpid(-1, &status, 0);
        if (pid < 0)
          {
            if (errno == EINTR)
              continue;
            throw RunFailure(std::string("sweep: waitpid failed: ") + std::strerror(errno));
          }
        const auto it = running.find(pid);
        if (it == running.end())
          continue;
        const auto [r, start] = it->second;
        running.erase(it);
        RunRecord &record = records[r];
        const auto end    = std::chrono::steady_clock::now();
        record.seconds    = std::chrono::duration<double>(end - start).count();
        record.finished   = since_start(end);
        if (WIFEXITED(status))
          record.exit_code = WEXITSTATUS(status);
        else
          record.exit_code = WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
        const std::filesystem::path folder = output / runs[r].name;
        if (record.exit_code == 0 && std::filesystem::exists(folder / "summary.json"))
          record.status = RunStatus::done;
        else
          {
            record.status          = RunStatus::failed;
            record.reason          = WIFSIGNALED(status)
                                         ? "killed by signal " + std::to_string(WTERMSIG(status))
                                         : "exit " + std::to_string(record.exit_code);
            const std::string last = last_line(folder / "run.log");
            if (!last.empty())
              record.reason += ": " + last;
          }
        report(r);
      }

    // Gather: one row per run, the varied parameters, then every result any run reported (in the
    // order first seen).
    std::vector<std::map<std::string, std::string>> results(runs.size());
    std::vector<double>                             wall(runs.size(), 0.0);
    std::vector<std::string>                        result_names;
    for (std::size_t r = 0; r < runs.size(); ++r)
      if (records[r].status != RunStatus::failed)
        {
          try
            {
              results[r] = read_results(output / runs[r].name / "summary.json", wall[r]);
            }
          catch (const RunFailure &failure)
            {
              // A damaged summary.json: counted as failed and moved aside (kept for a look),
              // so that the next re-run repeats the run.
              records[r].status    = RunStatus::failed;
              records[r].exit_code = -1;
              std::cout << runs[r].name << ": FAILED (" << failure.what()
                        << "; moved to summary.json.damaged)" << std::endl;
              std::error_code error;
              std::filesystem::rename(output / runs[r].name / "summary.json",
                                      output / runs[r].name / "summary.json.damaged",
                                      error);
              continue;
            }
          for (const auto &entry : results[r])
            if (std::find(result_names.begin(), result_names.end(), entry.first) ==
                result_names.end())
              result_names.push_back(entry.first);
        }
    std::ostringstream csv;
    csv << "run,status,exit_code,wall_seconds,process_seconds,started_s,finished_s";
    for (const auto &axis : sweep.axes)
      csv << ',' << csv_field(axis.path);
    for (const std::string &name : result_names)
      csv << ',' << csv_field(name);
    csv << '\n';
    std::size_t failed = 0, reused = 0;
    for (std::size_t r = 0; r < runs.size(); ++r)
      {
        const RunRecord &record = records[r];
        failed += record.status == RunStatus::failed;
        reused += record.status == RunStatus::reused;
        csv << csv_field(runs[r].name) << ','
            << (record.status == RunStatus::done     ? "done"
                : record.status == RunStatus::reused ? "reused"
                                                     : "failed")
            << ',' << record.exit_code << ',';
        if (record.status != RunStatus::failed)
          csv << std::setprecision(6) << wall[r];
        csv << ',';
        if (record.status != RunStatus::reused)
          csv << std::setprecision(6) << record.seconds << ',' << record.started << ','
              << record.finished;
        else
          csv << ",,";
        for (const std::string &value : runs[r].values)
          csv << ',' << csv_field(value);
        for (const std::string &name : result_names)
          {
            const auto it = results[r].find(name);
            csv << ',' << (it == results[r].end() ? "" : csv_field(it->second));
          }
        csv << '\n';
      }
    write_atomically(output / "sweep_results.csv", csv.str());

    if (!sweep.plots.empty() || !sweep.curves.empty())
      {
        JsonValue spec       = JsonValue::object();
        JsonValue parameters = JsonValue::array();
        JsonValue labels     = JsonValue::object();
        for (const auto &axis : sweep.axes)
          {
            parameters.push_back(JsonValue::string(axis.path));
            labels[axis.path] = JsonValue::string(axis.label);
          }
        spec["parameters"] = parameters;
        spec["labels"]     = labels;
        JsonValue plots    = JsonValue::array();
        for (const auto &plot : sweep.plots)
          {
            JsonValue p = JsonValue::object();
            p["x"]      = JsonValue::string(plot.parameter);
            p["y"]      = JsonValue::string(plot.result);
            p["file"]   = JsonValue::string("plot_" + file_name_safe(plot.result) + "_vs_" +
                                          file_name_safe(default_label(plot.parameter)) + ".png");
            plots.push_back(p);
          }
        spec["plots"]    = plots;
        JsonValue curves = JsonValue::array();
        for (const auto &curve : sweep.curves)
          {
            JsonValue c = JsonValue::object();
            c["csv"]    = JsonValue::string(curve.csv);
            c["x"]      = JsonValue::string(curve.x);
            c["y"]      = JsonValue::string(curve.y);
            c["file"]   = JsonValue::string("curve_" + file_name_safe(curve.y) + "_vs_" +
                                          file_name_safe(curve.x) + ".png");
            curves.push_back(c);
          }
        spec["curves"] = curves;
        write_atomically(output / "sweep_plots.json", spec.to_string() + "\n");
        write_atomically(output / "plot_sweep.py", plot_script);
        draw_plots(output / "plot_sweep.py", output, false);
      }

    std::cout << runs.size() << " runs: " << runs.size() - failed - reused << " done, " << reused
              << " finished earlier, " << failed << " failed\n"
              << "Results: " << (output / "sweep_results.csv").string() << std::endl;
    if (failed > 0)
      throw RunFailure("sweep: " + std::to_string(failed) + " of " + std::to_string(runs.size()) +
                       " runs failed (their logs are run.log in each run's folder); the others' "
                       "results are in " +
                       (output / "sweep_results.csv").string());
    return 0;
  }
} // namespace cellmech
