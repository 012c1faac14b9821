#include "cases/common/sweep.h"

#include "cases/common/command_line_options.h"
#include "cases/common/errors.h"
#include "cases/common/experiment.h"
#include "cases/common/json.h"
#include "cases/common/plotting.h"
#include "cases/common/scene.h"
#include "cases/common/scene_units.h"
#include "continuum/mpi_environment.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/utilities.h>

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <fcntl.h>
#include <mpi.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <utility>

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
          dealii::ParameterHandler prm;
          std::string              case_name;
          read_checked_scene(scene, prm, case_name);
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
      double      cpu_seconds = std::numeric_limits<double>::quiet_NaN(); ///< SweepRunOutcome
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
          const std::filesystem::path    &log,
          const std::vector<std::string> &environment)
    {
      std::vector<std::string> argv_storage{program.string()};
      argv_storage.insert(argv_storage.end(), args.begin(), args.end());
      std::vector<char *> argv;
      for (std::string &a : argv_storage)
        argv.push_back(a.data());
      argv.push_back(nullptr);
      std::vector<std::string> envp_storage = environment;
      std::vector<char *>      envp;
      for (std::string &e : envp_storage)
        envp.push_back(e.data());
      envp.push_back(nullptr);

      // posix_spawn (vfork-like in glibc: no copy of the parent's memory, so safe in an MPI
      // process with registered memory); the run gets no descriptor of this process but its
      // log and /dev/null (under MPI: no socket of the launcher's).
      posix_spawn_file_actions_t actions;
      posix_spawn_file_actions_init(&actions);
      posix_spawn_file_actions_addopen(
          &actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
      posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
      posix_spawn_file_actions_addclosefrom_np(&actions, STDERR_FILENO + 1);
      pid_t     pid = 0;
      const int status =
          posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), envp.data());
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


    /// The CPU seconds an earlier sweep recorded for a run (sweep_process.json); NaN without it.
    double
    read_cpu_seconds(const std::filesystem::path &usage)
    {
      boost::property_tree::ptree tree;
      try
        {
          boost::property_tree::read_json(usage.string(), tree);
          return tree.get<double>("cpu_seconds");
        }
      catch (const boost::property_tree::ptree_error &)
        {
          return std::numeric_limits<double>::quiet_NaN();
        }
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


    /// What one run of the sweep left: its record, and (when it succeeded) the results of its
    /// summary.json. Under MPI the rank that ran it sends this to rank 0.
    struct RunOutcome
    {
      RunRecord                          record;
      double                             wall = 0; ///< summary.json wall_seconds
      std::map<std::string, std::string> results;
      std::string note; ///< a line printed before the run's report (a damaged summary.json)
      int         rank = 0;
    };


    /// Byte strings for the messages between ranks (the ranks of one job run the same program on
    /// machines of one kind: numbers travel as their bytes).
    class Packer
    {
    public:
      template <typename T>
      void
      put(const T value)
      {
        bytes.append(reinterpret_cast<const char *>(&value), sizeof(T));
      }
      void
      put(const std::string &text)
      {
        put<std::uint64_t>(text.size());
        bytes += text;
      }
      std::string bytes;
    };

    class Unpacker
    {
    public:
      explicit Unpacker(const std::string &bytes)
          : bytes(bytes)
      {
      }
      template <typename T>
      T
      get()
      {
        if (position + sizeof(T) > bytes.size())
          throw std::logic_error("sweep: truncated message from a rank");
        T value;
        std::memcpy(&value, bytes.data() + position, sizeof(T));
        position += sizeof(T);
        return value;
      }
      std::string
      get_string()
      {
        const auto size = static_cast<std::size_t>(get<std::uint64_t>());
        if (position + size > bytes.size())
          throw std::logic_error("sweep: truncated message from a rank");
        std::string text = bytes.substr(position, size);
        position += size;
        return text;
      }

    private:
      const std::string &bytes;
      std::size_t        position = 0;
    };

    std::string
    pack(const std::size_t r, const RunOutcome &outcome)
    {
      Packer p;
      p.put<std::uint64_t>(r);
      p.put<int>(static_cast<int>(outcome.record.status));
      p.put<int>(outcome.record.exit_code);
      p.put<double>(outcome.record.seconds);
      p.put<double>(outcome.record.started);
      p.put<double>(outcome.record.finished);
      p.put<double>(outcome.record.cpu_seconds);
      p.put(outcome.record.reason);
      p.put<double>(outcome.wall);
      p.put<std::uint64_t>(outcome.results.size());
      for (const auto &[name, value] : outcome.results)
        {
          p.put(name);
          p.put(value);
        }
      p.put(outcome.note);
      p.put<int>(outcome.rank);
      return p.bytes;
    }

    std::pair<std::size_t, RunOutcome>
    unpack(const std::string &bytes)
    {
      Unpacker          u(bytes);
      RunOutcome        outcome;
      const std::size_t r        = static_cast<std::size_t>(u.get<std::uint64_t>());
      outcome.record.status      = static_cast<RunStatus>(u.get<int>());
      outcome.record.exit_code   = u.get<int>();
      outcome.record.seconds     = u.get<double>();
      outcome.record.started     = u.get<double>();
      outcome.record.finished    = u.get<double>();
      outcome.record.cpu_seconds = u.get<double>();
      outcome.record.reason      = u.get_string();
      outcome.wall               = u.get<double>();
      const auto n               = u.get<std::uint64_t>();
      for (std::uint64_t k = 0; k < n; ++k)
        {
          std::string name      = u.get_string();
          outcome.results[name] = u.get_string();
        }
      outcome.note = u.get_string();
      outcome.rank = u.get<int>();
      return {r, std::move(outcome)};
    }


    /// Whether this process was started by an MPI launcher (mpirun/mpiexec of Open MPI, MPICH or
    /// Intel MPI, srun with a PMI or PMIx plugin): only then does the sweep initialise MPI.

    /// The environment of a run's process: this one's without the variables by which an MPI
    /// launcher tells a process that it is a rank of its job (Open MPI's OMPI_* but the
    /// run-as-root permissions, PMIx's PMIX_*, PMI's PMI_*, Hydra's). A run that initialises MPI
    /// (a continuum case) then starts as a singleton of its own instead of trying to join the
    /// sweep's job as a rank it is not (Open MPI sets OMPI_MCA_ess=^singleton for its ranks).
    std::vector<std::string>
    run_environment()
    {
      const auto starts_with = [](const std::string &text, const char *prefix) {
        return text.rfind(prefix, 0) == 0;
      };
      std::vector<std::string> kept;
      for (char **entry = environ; *entry != nullptr; ++entry)
        {
          const std::string variable = *entry;
          const bool        launcher = (starts_with(variable, "OMPI_") &&
                                 !starts_with(variable, "OMPI_ALLOW_RUN_AS_ROOT")) ||
                                starts_with(variable, "PMIX_") || starts_with(variable, "PMI_") ||
                                starts_with(variable, "HYDRA_") || starts_with(variable, "HYDI_") ||
                                starts_with(variable, "MPI_LOCALRANKID=") ||
                                starts_with(variable, "MPI_LOCALNRANKS=");
          if (!launcher)
            kept.push_back(variable);
        }
      return kept;
    }


    /// The processes that share one sweep: just this one, or under an MPI launcher every rank of
    /// the job, rank 0 handing out the runs and gathering their outcomes.
    class SweepGroup
    {
    public:
      SweepGroup()
      {
        if (!continuum::launched_by_mpi())
          return;
        continuum::ensure_mpi_initialized();
        MPI_Comm_dup(MPI_COMM_WORLD, &comm);
        MPI_Comm_rank(comm, &rank_);
        MPI_Comm_size(comm, &size_);
        MPI_Comm node = MPI_COMM_NULL;
        MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &node);
        MPI_Comm_size(node, &on_node);
        MPI_Comm_free(&node);
      }
      ~SweepGroup()
      {
        if (comm != MPI_COMM_NULL)
          MPI_Comm_free(&comm);
      }
      SweepGroup(const SweepGroup &) = delete;
      SweepGroup &
      operator=(const SweepGroup &) = delete;

      int
      rank() const
      {
        return rank_;
      }
      int
      size() const
      {
        return size_;
      }
      /// Ranks of this job on this machine (they share its cores).
      int
      ranks_on_node() const
      {
        return on_node;
      }
      bool
      distributed() const
      {
        return size_ > 1;
      }
      MPI_Comm
      communicator() const
      {
        return comm;
      }

      /// Rank 0's value, on every rank.
      int
      broadcast(int value) const
      {
        if (distributed())
          MPI_Bcast(&value, 1, MPI_INT, 0, comm);
        return value;
      }
      /// The largest value of all ranks, on every rank.
      int
      maximum(int value) const
      {
        if (distributed())
          MPI_Allreduce(MPI_IN_PLACE, &value, 1, MPI_INT, MPI_MAX, comm);
        return value;
      }
      void
      barrier() const
      {
        if (distributed())
          MPI_Barrier(comm);
      }
      /// Stop every rank of the job: what is left when one rank cannot go on (the others would
      /// wait for it for ever).
      [[noreturn]] void
      abort(const std::string &message) const
      {
        std::cerr << "cellmech: internal error: sweep, rank " << rank_ << ": " << message
                  << std::endl;
        MPI_Abort(MPI_COMM_WORLD, 1);
        std::abort();
      }

    private:
      MPI_Comm comm    = MPI_COMM_NULL;
      int      rank_   = 0;
      int      size_   = 1;
      int      on_node = 1;
    };

    /// Message tags between the ranks of a sweep.
    enum Tag : int
    {
      tag_request = 1, ///< worker -> 0: give me a run (no data)
      tag_assign  = 2, ///< 0 -> worker: the run's index, or -1: none left
      tag_outcome = 3  ///< worker -> 0: a finished run (pack())
    };


    /// The runs this process has started: each its own `cellmech run` process, at most `jobs`
    /// at a time. A run that finished earlier (its summary.json exists) or cannot be started is
    /// concluded at once, without a process. A run with a checkpoint in its folder (interrupted
    /// earlier) is resumed from it (`cellmech run --resume`); a run that fails is started once
    /// more (resumed from its newest checkpoint), unless it was interrupted (exit 130, 143) or
    /// its input is bad (exit 2).
    class RunSlots
    {
    public:
      RunSlots(const SweepFile                            &sweep,
               const std::vector<SweepRun>                &runs,
               const std::filesystem::path                &output,
               const unsigned int                          threads,
               const std::chrono::steady_clock::time_point sweep_start,
               const int                                   rank)
          : sweep(sweep)
          , runs(runs)
          , output(output)
          , threads(threads)
          , sweep_start(sweep_start)
          , rank(rank)
          , self(own_executable())
          , environment(run_environment())
      {
      }

      std::size_t
      running() const
      {
        return children.size();
      }

      void
      start(const std::size_t r)
      {
        const std::filesystem::path folder = output / runs[r].name;
        RunRecord                   record;
        if (std::filesystem::exists(folder / "summary.json"))
          {
            record.status = RunStatus::reused;
            concluded.emplace_back(r, conclude(r, record));
            return;
          }
        std::vector<std::string> args{"run", sweep.scene.string()};
        for (const auto &[path, value] : runs[r].overrides)
          {
            args.push_back("--set");
            args.push_back(path + "=" + value);
          }
        const bool resume = std::filesystem::exists(folder / "checkpoint" / "manifest");
        if (resume)
          notes[r] += std::string(notes[r].empty() ? "" : "; ") + "resumed from its checkpoint";
        args.insert(args.end(),
                    {resume ? "--resume" : "--output",
                     folder.string(),
                     "--threads",
                     std::to_string(threads),
                     "--quiet"});
        const auto start = std::chrono::steady_clock::now();
        record.started   = since_start(start);
        try
          {
            std::filesystem::create_directories(folder);
            children[spawn(self, args, folder / "run.log", environment)] = {r, start};
          }
        catch (const std::exception &error)
          {
            // A run that cannot start fails alone, like one that crashes.
            record.status    = RunStatus::failed;
            record.exit_code = -1;
            record.finished  = record.started;
            record.reason    = error.what();
            concluded.emplace_back(r, conclude(r, record));
          }
      }

      /// The runs concluded since the last call. With `block`, wait for one if none is and some
      /// run.
      std::vector<std::pair<std::size_t, RunOutcome>>
      reap(const bool block)
      {
        while (!children.empty())
          {
            int           status = 0;
            struct rusage usage
            {
            };
            const bool  wait = block && concluded.empty();
            const pid_t pid  = wait4(-1, &status, wait ? 0 : WNOHANG, &usage);
            if (pid == 0)
              break;
            if (pid < 0)
              {
                if (errno == EINTR)
                  continue;
                throw RunFailure(std::string("sweep: wait4 failed: ") + std::strerror(errno));
              }
            const auto it = children.find(pid);
            if (it == children.end())
              continue;
            const auto [r, start] = it->second;
            children.erase(it);
            const auto seconds = [](const timeval &t) { return t.tv_sec + 1e-6 * t.tv_usec; };
            cpu_spent[r] += seconds(usage.ru_utime) + seconds(usage.ru_stime);
            RunRecord record;
            record.cpu_seconds = cpu_spent[r];
            const auto end     = std::chrono::steady_clock::now();
            record.seconds     = std::chrono::duration<double>(end - start).count();
            record.started     = since_start(start);
            record.finished    = since_start(end);
            if (WIFEXITED(status))
              record.exit_code = WEXITSTATUS(status);
            else
              record.exit_code = WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
            const std::filesystem::path folder = output / runs[r].name;
            if (record.exit_code == 0 && std::filesystem::exists(folder / "summary.json"))
              record.status = RunStatus::done;
            else if (retried.insert(r).second && record.exit_code != 2 && record.exit_code != 130 &&
                     record.exit_code != 143)
              {
                // Once more (a node lost, memory exhausted, a numerical failure that a resume
                // from the newest checkpoint may or may not repeat); the second outcome counts.
                notes[r] += std::string(notes[r].empty() ? "" : "; ") + "failed (exit " +
                            std::to_string(record.exit_code) + "), retried";
                this->start(r);
                continue;
              }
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
            concluded.emplace_back(r, conclude(r, record));
          }
        return std::exchange(concluded, {});
      }

    private:
      double
      since_start(const std::chrono::steady_clock::time_point t) const
      {
        return std::chrono::duration<double>(t - sweep_start).count();
      }

      /// The outcome of a finished run, with the results of its summary.json. A damaged
      /// summary.json makes the run a failed one and is moved aside (kept for a look), so that
      /// the next re-run repeats the run.
      RunOutcome
      conclude(const std::size_t r, const RunRecord &record)
      {
        RunOutcome outcome;
        outcome.record = record;
        outcome.rank   = rank;
        if (notes.count(r))
          outcome.note = runs[r].name + ": " + notes[r];
        if (record.status == RunStatus::failed)
          return outcome;
        const std::filesystem::path summary = output / runs[r].name / "summary.json";
        const std::filesystem::path usage   = output / runs[r].name / "sweep_process.json";
        try
          {
            outcome.results = read_results(summary, outcome.wall);
          }
        catch (const RunFailure &failure)
          {
            outcome.record.status    = RunStatus::failed;
            outcome.record.exit_code = -1;
            outcome.record.reason    = failure.what();
            outcome.note =
                runs[r].name + ": FAILED (" + failure.what() + "; moved to summary.json.damaged)";
            std::error_code error;
            std::filesystem::rename(summary, summary.string() + ".damaged", error);
            return outcome;
          }
        // The CPU time is kept next to the run for a later sweep that reuses it (`cellmech
        // study`'s cost); a record that cannot be written leaves the run as it is.
        if (record.status == RunStatus::reused)
          outcome.record.cpu_seconds = read_cpu_seconds(usage);
        else
          try
            {
              JsonValue process          = JsonValue::object();
              process["process_seconds"] = JsonValue::number(record.seconds);
              process["cpu_seconds"]     = JsonValue::number(record.cpu_seconds);
              write_atomically(usage, process.to_string() + "\n");
            }
          catch (const std::exception &error)
            {
              outcome.note = runs[r].name + ": its CPU time is not recorded (" + error.what() + ")";
            }
        return outcome;
      }

      const SweepFile                                                               &sweep;
      const std::vector<SweepRun>                                                   &runs;
      const std::filesystem::path                                                   &output;
      const unsigned int                                                             threads;
      const std::chrono::steady_clock::time_point                                    sweep_start;
      const int                                                                      rank;
      const std::filesystem::path                                                    self;
      const std::vector<std::string>                                                 environment;
      std::map<pid_t, std::pair<std::size_t, std::chrono::steady_clock::time_point>> children;
      std::vector<std::pair<std::size_t, RunOutcome>>                                concluded;
      std::set<std::size_t>              retried;   ///< runs started a second time
      std::map<std::size_t, double>      cpu_spent; ///< CPU seconds of every attempt
      std::map<std::size_t, std::string> notes;     ///< resumed, retried: reported with the run
    };
  } // namespace


  SweepFile
  SweepFile::read(const std::filesystem::path &file, const Extension *extension)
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
    std::string known_keywords = "scene, combine, vary, set, name, plot, curve";
    if (extension)
      for (const std::string &keyword : extension->keywords)
        known_keywords += ", " + keyword;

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
        const bool extended =
            extension &&
            std::count(extension->keywords.begin(), extension->keywords.end(), keyword) > 0;
        if (keywords.count(keyword) == 0 && !extended)
          throw fail("unknown keyword '" + keyword + "' (known: " + known_keywords + ")");
        if (extended)
          {
            if (value.empty())
              throw fail("'" + left + "' has no value");
            extension->statement(keyword, path, value, line);
            continue;
          }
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
          throw fail("unknown keyword '" + keyword + "' (known: " + known_keywords + ")");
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


  std::vector<std::string>
  split_sweep_values(const std::string &text)
  {
    return split(text, '|');
  }

  std::string
  sweep_default_label(const std::string &path)
  {
    return default_label(path);
  }

  std::string
  sweep_folder_safe(const std::string &text)
  {
    return file_name_safe(text);
  }

  std::string
  sweep_csv_field(const std::string &text)
  {
    return csv_field(text);
  }

  void
  check_sweep_run(const SweepFile &sweep, const SweepRun &run)
  {
    check_run_input(sweep, run);
  }


  std::vector<SweepRun>
  check_sweep(const SweepFile &sweep)
  {
    std::vector<SweepRun> runs = expand_sweep(sweep);
    for (const SweepRun &run : runs)
      check_run_input(sweep, run);
    return runs;
  }


  SweepOptions
  parse_sweep_options(const std::vector<std::string> &arguments, const std::string &command)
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
          throw InputError(command + ": unknown option '" + argument + "'; try 'cellmech help'");
        else if (file)
          throw InputError(command + ": unexpected argument '" + argument + "' (one " + command +
                           " file); try 'cellmech help'");
        else
          file = argument;
      }
    if (!file)
      throw InputError(command + ": missing the " + command + " file; try 'cellmech help'");
    options.file = *file;
    return options;
  }


  std::filesystem::path
  create_sweep_output(const SweepOptions &options, const std::filesystem::path &default_parent)
  {
    const std::filesystem::path output =
        options.output ? *options.output : default_parent / options.file.stem();
    std::error_code error;
    std::filesystem::create_directories(output, error);
    if (error || !std::filesystem::is_directory(output))
      throw InputError::at(output.string(),
                           0,
                           "",
                           "cannot create output folder: " +
                               (error ? error.message() : std::string("not a directory")));
    return output;
  }


  namespace
  {
    /// Run the sweep's runs on this process's slots; under MPI the runs are handed out one by
    /// one by rank 0 as slots free up (a queue: long and short runs mix), rank 0 running runs
    /// of its own as well. Returns, on rank 0 (or alone), the outcome of every run; on the
    /// other ranks nothing. `report` is called on rank 0 for each run as it concludes.
    std::vector<std::optional<RunOutcome>>
    execute_runs(const SweepPlan                                            &prepared,
                 const SweepGroup                                           &group,
                 const unsigned int                                          jobs,
                 const unsigned int                                          threads,
                 const std::function<void(std::size_t, const RunOutcome &)> &report)
    {
      const std::size_t n = prepared.runs.size();
      group.barrier(); // the ranks' clocks for started_s / finished_s start together
      RunSlots                               slots(prepared.sweep,
                     prepared.runs,
                     prepared.output,
                     threads,
                     std::chrono::steady_clock::now(),
                     group.rank());
      std::vector<std::optional<RunOutcome>> outcomes(group.rank() == 0 ? n : 0);
      std::size_t                            received = 0;
      const auto                             accept   = [&](const std::size_t r, RunOutcome o) {
        if (r >= n || outcomes[r])
          throw std::logic_error("sweep: run " + std::to_string(r) + " reported twice");
        outcomes[r] = std::move(o);
        ++received;
        report(r, *outcomes[r]);
      };

      if (!group.distributed())
        {
          std::size_t next = 0;
          while (next < n || slots.running() > 0)
            {
              while (next < n && slots.running() < jobs)
                slots.start(next++);
              for (auto &[r, outcome] : slots.reap(/*block=*/true))
                accept(r, std::move(outcome));
            }
          return outcomes;
        }

      const MPI_Comm comm = group.communicator();
      if (group.rank() == 0)
        {
          // Rank 0 never blocks: it polls its own runs and the messages of the others.
          long long next    = 0;
          int       retired = 0; // ranks told that no run is left
          while (received < n || retired < group.size() - 1)
            {
              bool busy = false;
              while (next < static_cast<long long>(n) && slots.running() < jobs)
                slots.start(static_cast<std::size_t>(next++));
              for (auto &[r, outcome] : slots.reap(/*block=*/false))
                {
                  accept(r, std::move(outcome));
                  busy = true;
                }
              int        flag = 0;
              MPI_Status status;
              while (MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, comm, &flag, &status) == MPI_SUCCESS &&
                     flag)
                {
                  busy = true;
                  if (status.MPI_TAG == tag_request)
                    {
                      MPI_Recv(nullptr,
                               0,
                               MPI_INT,
                               status.MPI_SOURCE,
                               tag_request,
                               comm,
                               MPI_STATUS_IGNORE);
                      long long assigned = next < static_cast<long long>(n) ? next++ : -1;
                      retired += assigned < 0;
                      MPI_Send(&assigned, 1, MPI_LONG_LONG, status.MPI_SOURCE, tag_assign, comm);
                    }
                  else if (status.MPI_TAG == tag_outcome)
                    {
                      int size = 0;
                      MPI_Get_count(&status, MPI_CHAR, &size);
                      std::string bytes(static_cast<std::size_t>(size), '\0');
                      MPI_Recv(bytes.data(),
                               size,
                               MPI_CHAR,
                               status.MPI_SOURCE,
                               tag_outcome,
                               comm,
                               MPI_STATUS_IGNORE);
                      auto [r, outcome] = unpack(bytes);
                      accept(r, std::move(outcome));
                    }
                  else
                    throw std::logic_error("sweep: unexpected message tag " +
                                           std::to_string(status.MPI_TAG));
                }
              if (!busy)
                std::this_thread::sleep_for(std::chrono::milliseconds(20));
            }
          return outcomes;
        }

      // The other ranks ask for a run whenever a slot is free and wait for their runs.
      bool more = true;
      while (more || slots.running() > 0)
        {
          while (more && slots.running() < jobs)
            {
              MPI_Send(nullptr, 0, MPI_INT, 0, tag_request, comm);
              long long assigned = -1;
              MPI_Recv(&assigned, 1, MPI_LONG_LONG, 0, tag_assign, comm, MPI_STATUS_IGNORE);
              if (assigned < 0)
                more = false;
              else
                slots.start(static_cast<std::size_t>(assigned));
            }
          for (auto &[r, outcome] : slots.reap(/*block=*/true))
            {
              std::string bytes = pack(r, outcome);
              MPI_Send(
                  bytes.data(), static_cast<int>(bytes.size()), MPI_CHAR, 0, tag_outcome, comm);
            }
        }
      return outcomes;
    }


    /// Rank 0 (or alone): sweep_results.csv and the plots from every run's outcome. Returns the
    /// number of failed runs.
    std::size_t
    write_sweep_results(const SweepPlan                              &prepared,
                        const std::vector<std::optional<RunOutcome>> &outcomes)
    {
      const SweepFile             &sweep  = prepared.sweep;
      const std::vector<SweepRun> &runs   = prepared.runs;
      const std::filesystem::path &output = prepared.output;

      // One row per run, the varied parameters, then every result any run reported (in the order
      // first seen).
      std::vector<std::string> result_names;
      for (std::size_t r = 0; r < runs.size(); ++r)
        for (const auto &entry : outcomes[r]->results)
          if (std::find(result_names.begin(), result_names.end(), entry.first) ==
              result_names.end())
            result_names.push_back(entry.first);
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
          const RunOutcome &outcome = *outcomes[r];
          const RunRecord  &record  = outcome.record;
          failed += record.status == RunStatus::failed;
          reused += record.status == RunStatus::reused;
          csv << csv_field(runs[r].name) << ','
              << (record.status == RunStatus::done     ? "done"
                  : record.status == RunStatus::reused ? "reused"
                                                       : "failed")
              << ',' << record.exit_code << ',';
          if (record.status != RunStatus::failed)
            csv << std::setprecision(6) << outcome.wall;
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
              const auto it = outcome.results.find(name);
              csv << ',' << (it == outcome.results.end() ? "" : csv_field(it->second));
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
      return failed;
    }
  } // namespace


  int
  run_sweep_plan(
      const SweepOptions                                                                 &options,
      const std::function<SweepPlan(const SweepOptions &)>                               &prepare,
      const std::function<void(const SweepPlan &, const std::vector<SweepRunOutcome> &)> &gather)
  {
    const SweepGroup group;

    // The input is read and checked on every rank; all agree on whether it is good before any
    // run starts (a rank that left alone would leave the others waiting). Only rank 0 reports an
    // error that every rank found; a rank that alone found one reports it with its number.
    std::optional<SweepPlan> prepared;
    std::exception_ptr       prepare_error;
    int                      prepare_code = 0; // 2: bad input, 1: anything else
    try
      {
        prepared = prepare(options);
      }
    catch (const InputError &)
      {
        prepare_error = std::current_exception();
        prepare_code  = 2;
      }
    catch (...)
      {
        prepare_error = std::current_exception();
        prepare_code  = 1;
      }
    const int root_code  = group.broadcast(prepare_code);
    const int worst_code = group.maximum(prepare_code);
    if (prepare_error && group.rank() == 0)
      std::rethrow_exception(prepare_error);
    if (prepare_error && root_code == 0)
      {
        try
          {
            std::rethrow_exception(prepare_error);
          }
        catch (const InputError &error)
          {
            throw InputError(error.what() + (" (rank " + std::to_string(group.rank()) + ")"));
          }
      }
    if (worst_code != 0)
      {
        if (group.rank() == 0)
          throw InputError("sweep: another rank of the job could not read the input (its error "
                           "is above)");
        return worst_code;
      }

    // Threads per run: the cores of this machine shared by the ranks on it and their runs.
    const unsigned int cores   = std::max(1u, std::thread::hardware_concurrency());
    const unsigned int share   = options.jobs * static_cast<unsigned int>(group.ranks_on_node());
    const unsigned int threads = options.threads ? options.threads : std::max(1u, cores / share);

    const std::vector<SweepRun> &runs     = prepared->runs;
    std::size_t                  finished = 0;
    const auto                   report   = [&](const std::size_t r, const RunOutcome &outcome) {
      ++finished;
      const RunRecord &record = outcome.record;
      if (!outcome.note.empty())
        std::cout << outcome.note << '\n';
      std::cout << "[" << finished << "/" << runs.size() << "] " << runs[r].name << ": ";
      if (record.status == RunStatus::reused)
        std::cout << "finished earlier, skipped";
      else if (record.status == RunStatus::done)
        std::cout << "done in " << std::fixed << std::setprecision(1) << record.seconds << " s";
      else
        std::cout << "FAILED (" << record.reason
                  << "), log: " << (prepared->output / runs[r].name / "run.log").string();
      if (group.distributed())
        std::cout << " [rank " << outcome.rank << "]";
      std::cout << std::defaultfloat << std::endl;
    };

    std::vector<std::optional<RunOutcome>> outcomes;
    try
      {
        outcomes = execute_runs(*prepared, group, options.jobs, threads, report);
      }
    catch (const std::exception &error)
      {
        if (group.distributed())
          group.abort(error.what()); // the other ranks would wait for this one for ever
        throw;
      }

    // Rank 0 gathers and writes; every rank leaves with its exit code.
    std::size_t        failed = 0;
    std::exception_ptr error;
    int                code = 0;
    if (group.rank() == 0)
      {
        try
          {
            failed = write_sweep_results(*prepared, outcomes);
            if (gather)
              {
                std::vector<SweepRunOutcome> gathered;
                for (const auto &outcome : outcomes)
                  {
                    SweepRunOutcome o;
                    o.succeeded    = outcome->record.status != RunStatus::failed;
                    o.reused       = outcome->record.status == RunStatus::reused;
                    o.wall_seconds = outcome->wall;
                    o.cpu_seconds  = outcome->record.cpu_seconds;
                    o.results      = outcome->results;
                    gathered.push_back(std::move(o));
                  }
                gather(*prepared, gathered);
              }
            code = failed > 0 ? 3 : 0;
          }
        catch (const InputError &)
          {
            error = std::current_exception();
            code  = 2;
          }
        catch (const RunFailure &)
          {
            error = std::current_exception();
            code  = 3;
          }
        catch (...)
          {
            error = std::current_exception();
            code  = 1;
          }
      }
    code = group.broadcast(code);
    if (group.rank() != 0)
      return code;
    if (error)
      std::rethrow_exception(error);
    if (failed > 0)
      throw RunFailure("sweep: " + std::to_string(failed) + " of " + std::to_string(runs.size()) +
                       " runs failed (their logs are run.log in each run's folder); the others' "
                       "results are in " +
                       (prepared->output / "sweep_results.csv").string());
    return 0;
  }


  int
  sweep_command(const std::vector<std::string> &arguments)
  {
    const auto prepare = [](const SweepOptions &options) {
      SweepPlan plan{SweepFile::read(options.file), {}, {}};
      plan.runs   = check_sweep(plan.sweep);
      plan.output = create_sweep_output(options, std::filesystem::path("results") / "sweeps");
      return plan;
    };
    return run_sweep_plan(parse_sweep_options(arguments, "sweep"), prepare, {});
  }
} // namespace cellmech
