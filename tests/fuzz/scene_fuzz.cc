// A seeded mutation fuzzer for the program's input readers: scene files (.prm, .json) through
// read_checked_scene() -- both passes and every registered case's parse_parameters() -- and sweep
// files through SweepFile::read() and check_sweep(). Every mutated input must end as the program
// would end on it with exit 0 (accepted, nothing printed) or exit 2 (one line on stderr); anything
// else is a finding: exit 1 (an exception the program did not expect), a message of more than one
// line, an input that takes longer than the per-input limit (a hang), or a crash or sanitizer
// report (the process dies; the input is then still in WORK/current.*). With --program-every K,
// every K-th rejected input is also run through the program's whole command line in a child
// process (this executable again, as `run FILE --output DIR --quiet` or `sweep FILE --output DIR`,
// which it hands to cellmech::run_main with every case linked in): exit 2, the same single stderr
// line, nothing else printed, and no DIR afterwards.
//
//   cellmech_scene_fuzz --work DIR [--inputs N] [--seed S] [--max-seconds T]
//                       [--input-time-limit T] [--program-every K] SEED...
//
// A SEED is a file or a folder of files (.prm, .json, .sweep). Relative `include` lines of a .prm
// seed and the `scene =` line of a sweep seed are made absolute before mutating, so that the
// mutated copies in DIR still find what their seed names. Findings are copied to DIR/findings/;
// docs/reliability.md says how a finding becomes a regression input (tests/fuzz/corpus/).

#include "cases/common/cli.h"
#include "cases/common/experiment.h"
#include "cases/common/scene.h"
#include "cases/common/sweep.h"

#include <deal.II/base/parameter_handler.h>

#include <sys/wait.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace
{
  struct Options
  {
    fs::path              work;
    std::size_t           inputs           = 1000;
    std::uint64_t         seed             = 1;
    double                max_seconds      = 0; ///< 0: no limit on the whole run
    double                input_time_limit = 10;
    std::size_t           program_every    = 0; ///< 0: never
    std::vector<fs::path> seeds;
  };

  enum class Kind
  {
    scene,
    sweep
  };

  struct SeedInput
  {
    fs::path    origin;
    std::string extension; ///< ".prm", ".json", ".sweep"
    std::string text;
    Kind        kind;
  };


  std::string
  read_text(const fs::path &file)
  {
    std::ifstream      in(file, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }


  void
  write_text(const fs::path &file, const std::string &text)
  {
    std::ofstream out(file, std::ios::binary);
    out << text;
  }


  /// `include X` (.prm) and `scene = X` (.sweep) with a relative X, made absolute against the
  /// seed's folder.
  std::string
  absolute_references(const std::string &text, const fs::path &folder, const Kind kind)
  {
    std::istringstream in(text);
    std::string        line, result;
    while (std::getline(in, line))
      {
        const std::string keyword = kind == Kind::scene ? "include" : "scene";
        const std::size_t start   = line.find_first_not_of(" \t");
        if (start != std::string::npos && line.compare(start, keyword.size(), keyword) == 0)
          {
            std::size_t value = start + keyword.size();
            if (kind == Kind::sweep)
              value = line.find('=', value) == std::string::npos ? value : line.find('=') + 1;
            value                 = line.find_first_not_of(" \t", value);
            const std::size_t end = line.find_first_of(" \t#", value);
            if (value != std::string::npos)
              {
                const fs::path reference = line.substr(value, end - value);
                if (reference.is_relative())
                  line = line.substr(0, value) + (folder / reference).lexically_normal().string() +
                         (end == std::string::npos ? "" : line.substr(end));
              }
          }
        result += line + '\n';
      }
    return result;
  }


  std::vector<SeedInput>
  load_seeds(const std::vector<fs::path> &paths)
  {
    std::vector<fs::path> files;
    for (const fs::path &path : paths)
      if (fs::is_directory(path))
        for (const auto &entry : fs::recursive_directory_iterator(path))
          files.push_back(entry.path());
      else
        files.push_back(path);
    std::sort(files.begin(), files.end());

    std::vector<SeedInput> seeds;
    for (const fs::path &file : files)
      {
        const std::string extension = file.extension().string();
        if (extension != ".prm" && extension != ".json" && extension != ".sweep")
          continue;
        const Kind kind = extension == ".sweep" ? Kind::sweep : Kind::scene;
        seeds.push_back(
            {file,
             extension,
             absolute_references(read_text(file), fs::absolute(file).parent_path(), kind),
             kind});
      }
    return seeds;
  }


  /// Tokens that mean something to one of the readers, and values at the edges of what a
  /// pattern or a number parser accepts.
  const std::vector<std::string> dictionary = {"subsection ",
                                               "end\n",
                                               "set ",
                                               " = ",
                                               "include ",
                                               "Case",
                                               "vary ",
                                               "scene = ",
                                               "combine = ",
                                               "zip",
                                               "product",
                                               "plot = ",
                                               " vs ",
                                               "curve = ",
                                               "name ",
                                               " | ",
                                               "{",
                                               "}",
                                               "[",
                                               "]",
                                               "\"",
                                               ":",
                                               ",",
                                               "null",
                                               "true",
                                               "false",
                                               "\"value\": ",
                                               "nan",
                                               "inf",
                                               "-inf",
                                               "-1",
                                               "0",
                                               "-0",
                                               "1e308",
                                               "1e-320",
                                               "1e999",
                                               "4294967296",
                                               "-2147483649",
                                               "18446744073709551616",
                                               "0x10",
                                               "\\",
                                               "#",
                                               "\n",
                                               "\r\n",
                                               "\t",
                                               "/",
                                               "..",
                                               "Units",
                                               "Mapping",
                                               "custom",
                                               "{a,b}",
                                               std::string(1, '\0'),
                                               "\xff\xfe",
                                               "\xc3\xa9"};


  class Mutator
  {
  public:
    Mutator(const std::vector<SeedInput> &seeds, const std::uint64_t seed)
        : seeds(seeds)
        , random(seed)
    {
    }

    std::size_t
    pick(const std::size_t n)
    {
      return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(random);
    }

    /// One to four stacked mutations of one seed.
    SeedInput
    next()
    {
      SeedInput input = seeds[pick(seeds.size())];
      for (std::size_t m = 1 + pick(4); m-- > 0;)
        mutate(input.text);
      return input;
    }

  private:
    void
    mutate(std::string &text)
    {
      const std::size_t at = pick(text.size() + 1);
      switch (pick(10))
        {
          case 0: // flip a bit
            if (!text.empty())
              text[pick(text.size())] ^= static_cast<char>(1u << pick(8));
            break;
          case 1: // a random byte
            if (!text.empty())
              text[pick(text.size())] = static_cast<char>(pick(256));
            break;
          case 2: // delete a span
            text.erase(at, 1 + pick(16));
            break;
          case 3: // insert a token
            text.insert(at, dictionary[pick(dictionary.size())]);
            break;
          case 4: // replace a number (or the next word) by a token
            {
              const std::size_t start = text.find_first_of("0123456789", at);
              if (start == std::string::npos)
                break;
              const std::size_t end = text.find_first_not_of("0123456789.eE+-", start);
              text.replace(start,
                           (end == std::string::npos ? text.size() : end) - start,
                           dictionary[pick(dictionary.size())]);
              break;
            }
          case 5: // duplicate a line (a repeated vary line multiplies a sweep)
          case 6: // delete a line
            {
              const std::size_t start = text.rfind('\n', at == 0 ? 0 : at - 1);
              const std::size_t begin = start == std::string::npos ? 0 : start + 1;
              const std::size_t end   = text.find('\n', begin);
              const std::string line =
                  text.substr(begin, (end == std::string::npos ? text.size() : end + 1) - begin);
              if (pick(2) == 0)
                text.insert(begin, line);
              else
                text.erase(begin, line.size());
              break;
            }
          case 7: // splice a piece of another seed
            {
              const std::string &other = seeds[pick(seeds.size())].text;
              const std::size_t  from  = pick(other.size());
              text.insert(at, other.substr(from, 1 + pick(200)));
              break;
            }
          case 8: // truncate
            text.resize(at);
            break;
          case 9: // a long value
            text.insert(at, std::string(1 + pick(5000), "a9 ,|{"[pick(6)]));
            break;
        }
    }

    const std::vector<SeedInput> &seeds;
    std::mt19937_64               random;
  };


  /// What the program says about one input, in process.
  struct Verdict
  {
    int         exit_code = 0;
    std::string message;
  };

  Verdict
  check_in_process(const fs::path &file, const Kind kind)
  {
    std::ostringstream err;
    const int          code = cellmech::report_errors(
        [&]() {
          if (kind == Kind::scene)
            {
              const cellmech::Scene    scene(file, {});
              dealii::ParameterHandler prm;
              std::string              case_name;
              cellmech::read_checked_scene(scene, prm, case_name);
            }
          else
            cellmech::check_sweep(cellmech::SweepFile::read(file));
          return 0;
        },
        err);
    return {code, err.str()};
  }


  /// What is wrong with a verdict, or "" when it is one the program may give.
  std::string
  judge(const Verdict &verdict)
  {
    const auto lines = std::count(verdict.message.begin(), verdict.message.end(), '\n');
    if (verdict.exit_code == 0 && !verdict.message.empty())
      return "exit 0 with a message";
    if (verdict.exit_code != 0 && verdict.exit_code != 2)
      return "exit " + std::to_string(verdict.exit_code);
    if (verdict.exit_code == 2 && (lines != 1 || verdict.message.back() != '\n'))
      return "a message of " + std::to_string(lines) + " lines";
    return "";
  }


  /// This executable as the program (`run FILE --output DIR --quiet`, `sweep FILE --output DIR`)
  /// in a child process, killed after `limit` seconds; the exit code (-1 when killed), and stderr
  /// and stdout together.
  Verdict
  run_program(const fs::path &file,
              const Kind      kind,
              const fs::path &output,
              const fs::path &log,
              const double    limit)
  {
    // Everything the child needs is made before fork(): only async-signal-safe calls after it.
    std::vector<std::string> arguments = {fs::read_symlink("/proc/self/exe").string(),
                                          kind == Kind::scene ? "run" : "sweep",
                                          file.string(),
                                          "--output",
                                          output.string()};
    if (kind == Kind::scene)
      arguments.push_back("--quiet");
    std::vector<char *> argv;
    for (std::string &argument : arguments)
      argv.push_back(argument.data());
    argv.push_back(nullptr);
    const std::string log_name = log.string();

    const pid_t child = fork();
    if (child == 0)
      {
        const int out = open(log_name.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(out, STDOUT_FILENO);
        dup2(out, STDERR_FILENO);
        execv(argv[0], argv.data());
        _exit(127);
      }
    const auto start  = std::chrono::steady_clock::now();
    int        status = 0;
    while (waitpid(child, &status, WNOHANG) == 0)
      {
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > limit)
          {
            kill(child, SIGKILL);
            waitpid(child, &status, 0);
            return {-1, read_text(log)};
          }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), read_text(log)};
  }


  Options
  parse_options(int argc, char **argv)
  {
    Options options;
    for (int i = 1; i < argc; ++i)
      {
        const std::string argument = argv[i];
        const auto        value    = [&]() -> std::string {
          if (i + 1 >= argc)
            throw std::invalid_argument(argument + " expects a value");
          return argv[++i];
        };
        if (argument == "--work")
          options.work = value();
        else if (argument == "--inputs")
          options.inputs = std::stoul(value());
        else if (argument == "--seed")
          options.seed = std::stoull(value());
        else if (argument == "--max-seconds")
          options.max_seconds = std::stod(value());
        else if (argument == "--input-time-limit")
          options.input_time_limit = std::stod(value());
        else if (argument == "--program-every")
          options.program_every = std::stoul(value());
        else
          options.seeds.push_back(argument);
      }
    if (options.work.empty() || options.seeds.empty())
      throw std::invalid_argument("usage: cellmech_scene_fuzz --work DIR [options] SEED...");
    return options;
  }


  // The watchdog: the input now being checked and when it started; a hang cannot be unwound, so
  // the watchdog reports it and ends the process, leaving the input in WORK/current.*.
  std::atomic<double> input_started{-1};
  std::atomic<double> input_limit{10};
  std::string         current_input_path;

  double
  now_seconds()
  {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

  void
  watch()
  {
    for (;;)
      {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        const double started = input_started.load();
        if (started >= 0 && now_seconds() - started > input_limit.load())
          {
            std::cerr << "FINDING: hang: more than " << input_limit.load() << " s on "
                      << current_input_path << std::endl;
            std::_Exit(3);
          }
      }
  }
} // namespace


int
main(int argc, char **argv)
{
  if (argc > 1 && (std::string(argv[1]) == "run" || std::string(argv[1]) == "sweep"))
    return cellmech::run_main(argc, argv);

  Options options;
  try
    {
      options = parse_options(argc, argv);
    }
  catch (const std::exception &error)
    {
      std::cerr << error.what() << '\n';
      return 64;
    }
  cellmech::quiet_dealii();

  const std::vector<SeedInput> seeds = load_seeds(options.seeds);
  if (seeds.empty())
    {
      std::cerr << "no seed files (.prm, .json, .sweep)\n";
      return 64;
    }
  fs::remove_all(options.work);
  fs::create_directories(options.work / "findings");
  const fs::path output = options.work / "output";
  input_limit           = options.input_time_limit;
  std::thread(watch).detach();

  // The seeds themselves first (each must be judged like a mutant), then the mutants.
  Mutator     mutator(seeds, options.seed);
  std::size_t checked = 0, accepted = 0, rejected = 0, through_program = 0, findings = 0;
  const auto  start = now_seconds();
  for (std::size_t n = 0; n < seeds.size() + options.inputs; ++n)
    {
      if (options.max_seconds > 0 && now_seconds() - start > options.max_seconds)
        break;
      const SeedInput input = n < seeds.size() ? seeds[n] : mutator.next();
      const fs::path  file  = options.work / ("current" + input.extension);
      current_input_path    = file.string();
      write_text(file, input.text);

      input_started         = now_seconds();
      const Verdict verdict = check_in_process(file, input.kind);
      input_started         = -1;
      ++checked;
      accepted += verdict.exit_code == 0;
      rejected += verdict.exit_code == 2;

      std::string finding = judge(verdict);
      if (finding.empty() && verdict.exit_code == 2 && options.program_every > 0 &&
          rejected % options.program_every == 0)
        {
          ++through_program;
          const Verdict program = run_program(
              file, input.kind, output, options.work / "program.log", options.input_time_limit);
          if (program.exit_code != 2)
            finding = "the program: exit " + std::to_string(program.exit_code);
          else if (program.message != verdict.message)
            finding = "the program printed '" + program.message + "', in process '" +
                      verdict.message + "'";
          else if (fs::exists(output))
            finding = "the program left " + output.string() + " behind";
          fs::remove_all(output);
        }
      if (!finding.empty())
        {
          ++findings;
          const fs::path kept =
              options.work / "findings" / ("finding_" + std::to_string(findings) + input.extension);
          fs::copy_file(file, kept, fs::copy_options::overwrite_existing);
          std::cerr << "FINDING: " << finding << " (seed " << input.origin.filename().string()
                    << ", kept as " << kept.string() << "): " << verdict.message;
        }
    }
  fs::remove(options.work / ("current.prm"));
  fs::remove(options.work / ("current.json"));
  fs::remove(options.work / ("current.sweep"));

  std::cout << "scene fuzz: " << checked << " inputs (" << seeds.size() << " seeds, seed "
            << options.seed << "), " << accepted << " accepted (exit 0), " << rejected
            << " rejected (exit 2, one line), " << through_program
            << " of them also through the whole program, " << findings << " findings, "
            << now_seconds() - start << " s" << std::endl;
  return findings == 0 ? 0 : 1;
}
