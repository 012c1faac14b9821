#include "cases/common/study.h"

#include "cases/common/errors.h"
#include "cases/common/json.h"
#include "cases/common/plotting.h"
#include "cases/common/result_sink.h"

#include <deal.II/base/utilities.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>

namespace cellmech
{
  namespace
  {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();

    /// A number as the study files and summary.json results spell them; nullopt if it is not one.
    std::optional<double>
    parse_number(const std::string &text)
    {
      const std::string trimmed = dealii::Utilities::trim(text);
      if (trimmed.empty())
        return std::nullopt;
      try
        {
          std::size_t  used  = 0;
          const double value = std::stod(trimmed, &used);
          if (used != trimmed.size())
            return std::nullopt;
          return value;
        }
      catch (const std::exception &)
        {
          return std::nullopt;
        }
    }

    const std::map<std::string, StudyErrorKind> error_kinds{
        {"absolute", StudyErrorKind::absolute},
        {"relative", StudyErrorKind::relative},
        {"standard errors", StudyErrorKind::standard_errors},
        {"relative L2", StudyErrorKind::relative_l2}};

    std::string
    kind_name(const StudyErrorKind kind)
    {
      for (const auto &[name, k] : error_kinds)
        if (k == kind)
          return name;
      return "";
    }

    /// "FILE.csv: Y vs X" -> {FILE.csv, Y, X}; nullopt if it is not of that form.
    std::optional<std::array<std::string, 3>>
    parse_curve(const std::string &text)
    {
      const auto colon = text.find(':');
      if (colon == std::string::npos)
        return std::nullopt;
      const std::string file = dealii::Utilities::trim(text.substr(0, colon));
      const std::string rest = text.substr(colon + 1);
      const auto        vs   = rest.find(" vs ");
      if (file.empty() || vs == std::string::npos)
        return std::nullopt;
      const std::string y = dealii::Utilities::trim(rest.substr(0, vs)),
                        x = dealii::Utilities::trim(rest.substr(vs + 4));
      if (y.empty() || x.empty())
        return std::nullopt;
      return std::array<std::string, 3>{file, y, x};
    }
  } // namespace


  StudyFile
  StudyFile::read(const std::filesystem::path &file)
  {
    const std::string label = file.string();
    StudyFile         study;
    unsigned int      seeds_line = 0, reference_line = 0, cost_line = 0;
    std::map<std::string, std::pair<std::string, unsigned int>> stderr_lines;
    std::map<std::string, std::pair<std::string, unsigned int>> value_lines;

    SweepFile::Extension extension;
    extension.keywords  = {"seeds", "reference", "error", "stderr", "cost"};
    extension.statement = [&](const std::string &keyword,
                              const std::string &path,
                              const std::string &value,
                              const unsigned int line) {
      const auto fail = [&](const std::string &reason) {
        return InputError::at(label, line, "", reason);
      };
      const auto needs_path = [&](const std::string &form) {
        if (path.empty())
          throw fail("'" + keyword + "' needs a parameter: '" + form + "'");
      };
      if (keyword == "seeds")
        {
          needs_path("seeds Section/Name = 1 | 2 | 3");
          if (study.seeds)
            throw fail("a second 'seeds' line (first on line " + std::to_string(seeds_line) + ")");
          SweepFile::Axis axis{path, sweep_default_label(path), split_sweep_values(value), line};
          std::set<std::string> seen;
          for (const std::string &v : axis.values)
            {
              if (v.empty())
                throw fail("seeds " + path + ": an empty value in '" + value + "'");
              if (!seen.insert(v).second)
                throw fail("seeds " + path + ": the value '" + v + "' appears twice");
            }
          study.seeds = axis;
          seeds_line  = line;
        }
      else if (keyword == "reference")
        {
          const auto        blank = path.find_first_of(" \t");
          const std::string form  = path.substr(0, blank);
          const std::string rest =
              blank == std::string::npos ? "" : dealii::Utilities::trim(path.substr(blank + 1));
          if (path.empty())
            {
              if (!study.reference_variant.empty())
                throw fail("a second 'reference = VARIANT' (first on line " +
                           std::to_string(reference_line) + ")");
              study.reference_variant = value;
              reference_line          = line;
            }
          else if (form == "set" && !rest.empty())
            study.reference_overrides.emplace_back(rest, value);
          else if (form == "value" && !rest.empty())
            {
              if (value_lines.count(rest))
                throw fail("reference value " + rest + ": given twice (first on line " +
                           std::to_string(value_lines[rest].second) + ")");
              value_lines[rest] = {value, line};
            }
          else
            throw fail("cannot parse 'reference " + path +
                       "': expected 'reference = VARIANT', 'reference set Section/Name = VALUE' "
                       "or 'reference value RESULT = NUMBER [+- SE]'");
        }
      else if (keyword == "error")
        {
          needs_path("error RESULT = absolute|relative|standard errors' or 'error FILE.csv: "
                     "YCOL vs XCOL = relative L2");
          const auto kind = error_kinds.find(value);
          if (kind == error_kinds.end())
            throw fail("error " + path +
                       ": expected 'absolute', 'relative', 'standard errors' "
                       "or 'relative L2', got '" +
                       value + "'");
          Observable observable;
          observable.result = path;
          observable.kind   = kind->second;
          observable.line   = line;
          const auto curve  = parse_curve(path);
          if (curve)
            {
              observable.csv = (*curve)[0];
              observable.y   = (*curve)[1];
              observable.x   = (*curve)[2];
            }
          else if (path.find(':') != std::string::npos)
            throw fail("error " + path + ": a curve is 'FILE.csv: YCOLUMN vs XCOLUMN'");
          if (curve && observable.kind != StudyErrorKind::relative_l2)
            throw fail("error " + path + ": a curve's error is 'relative L2', got '" + value + "'");
          if (!curve && observable.kind == StudyErrorKind::relative_l2)
            throw fail("error " + path +
                       ": 'relative L2' is the error of a curve "
                       "('FILE.csv: YCOLUMN vs XCOLUMN'), not of a result");
          for (const Observable &o : study.observables)
            if (o.result == path)
              throw fail("error " + path + ": given twice (first on line " +
                         std::to_string(o.line) + ")");
          study.observables.push_back(observable);
        }
      else if (keyword == "stderr")
        {
          needs_path("stderr RESULT = RESULT_STDERR");
          if (stderr_lines.count(path))
            throw fail("stderr " + path + ": given twice");
          stderr_lines[path] = {value, line};
        }
      else if (keyword == "cost")
        {
          if (!path.empty())
            throw fail("cannot parse 'cost " + path + "': expected 'cost = cpu|wall|solution'");
          if (value != "cpu" && value != "wall" && value != "solution")
            throw fail("cost: expected 'cpu', 'wall' or 'solution', got '" + value + "'");
          if (cost_line)
            throw fail("a second 'cost' (first on line " + std::to_string(cost_line) + ")");
          study.cost = value;
          cost_line  = line;
        }
    };
    study.sweep = SweepFile::read(file, &extension);

    // What needs the whole file.
    const auto fail_at = [&](const unsigned int line, const std::string &reason) {
      return InputError::at(label, line, "", reason);
    };
    if (study.observables.empty())
      throw fail_at(0, "no 'error RESULT = absolute|relative|standard errors' line");
    const auto find_observable = [&](const std::string &result) {
      return std::find_if(study.observables.begin(),
                          study.observables.end(),
                          [&](const Observable &o) { return o.csv.empty() && o.result == result; });
    };
    for (const auto &[result, entry] : stderr_lines)
      {
        const auto observable = find_observable(result);
        if (observable == study.observables.end())
          throw fail_at(entry.second, "stderr " + result + ": not a result of an 'error' line");
        observable->stderr_result = entry.first;
      }
    for (const auto &[result, entry] : value_lines)
      {
        const auto observable = find_observable(result);
        if (observable == study.observables.end())
          throw fail_at(entry.second,
                        "reference value " + result + ": not a result of an 'error' line");
        // "V" or "V +- SE"
        const auto        pm     = entry.first.find("+-");
        const std::string v      = entry.first.substr(0, pm);
        const auto        number = parse_number(v);
        const auto        se     = pm == std::string::npos ? std::optional<double>()
                                                           : parse_number(entry.first.substr(pm + 2));
        if (!number || !std::isfinite(*number) || (pm != std::string::npos && (!se || !(*se > 0))))
          throw fail_at(entry.second,
                        "reference value " + result +
                            ": expected 'NUMBER' or 'NUMBER +- SE' "
                            "(SE > 0), got '" +
                            entry.first + "'");
        observable->value    = number;
        observable->value_se = se;
      }
    if (study.seeds)
      for (const auto &axis : study.sweep.axes)
        if (axis.path == study.seeds->path)
          throw fail_at(study.seeds->line,
                        "seeds " + axis.path + ": also varied (line " + std::to_string(axis.line) +
                            ")");
    if (study.seeds)
      for (const auto &[path, value] : study.sweep.fixed)
        if (path == study.seeds->path)
          throw fail_at(study.seeds->line, "seeds " + path + ": also 'set' in every run");

    const bool run_reference =
        !study.reference_variant.empty() || !study.reference_overrides.empty();
    if (!study.reference_variant.empty() && !study.reference_overrides.empty())
      throw fail_at(reference_line,
                    "reference: either a variant of the study ('reference = VARIANT') or a run "
                    "of its own ('reference set ...'), not both");
    const bool reference_has_se = study.seeds && study.seeds->values.size() > 1;
    for (const Observable &o : study.observables)
      {
        if (!o.value && !run_reference)
          throw fail_at(o.line,
                        "error " + o.result +
                            ": no reference (give 'reference = VARIANT', "
                            "'reference set Section/Name = VALUE' or 'reference value " +
                            o.result + " = NUMBER')");
        if (o.kind == StudyErrorKind::standard_errors &&
            (o.value ? !o.value_se : !reference_has_se && o.stderr_result.empty()))
          throw fail_at(
              o.line,
              "error " + o.result +
                  ": 'standard errors' needs the reference's "
                  "standard error (several seeds, a 'stderr' result, or 'reference value " +
                  o.result + " = NUMBER +- SE')");
      }
    return study;
  }


  std::pair<std::vector<SweepRun>, StudyPlan>
  expand_study(const StudyFile &study)
  {
    const std::vector<SweepRun>    variants = expand_sweep(study.sweep);
    std::vector<SweepRun>          runs;
    StudyPlan                      plan;
    const std::vector<std::string> seeds =
        study.seeds ? study.seeds->values : std::vector<std::string>{""};

    // One variant: its runs, one per seed (the seed axis last in the values).
    const auto add_variant =
        [&](const std::string                                      &name,
            const std::vector<std::string>                         &values,
            const std::vector<std::pair<std::string, std::string>> &overrides) {
          StudyPlan::Variant variant{name, values, {}};
          for (const std::string &seed : seeds)
            {
              SweepRun run{name, values, overrides};
              if (study.seeds)
                {
                  run.name += "__" + study.seeds->label + "_" + sweep_folder_safe(seed);
                  run.values.push_back(seed);
                  run.overrides.emplace_back(study.seeds->path, seed);
                }
              for (const SweepRun &other : runs)
                if (other.name == run.name)
                  throw InputError::at(study.sweep.file.string(),
                                       0,
                                       "",
                                       "two runs would share the folder '" + run.name +
                                           "' (values that differ only in characters a folder "
                                           "name cannot hold)");
              variant.runs.push_back(runs.size());
              runs.push_back(std::move(run));
            }
          plan.variants.push_back(std::move(variant));
        };

    if (!study.reference_overrides.empty())
      {
        auto overrides = study.sweep.fixed;
        overrides.insert(
            overrides.end(), study.reference_overrides.begin(), study.reference_overrides.end());
        add_variant("reference", std::vector<std::string>(study.sweep.axes.size()), overrides);
        plan.reference = 0;
      }
    for (const SweepRun &variant : variants)
      add_variant(variant.name, variant.values, variant.overrides);

    if (!study.reference_variant.empty())
      {
        const auto found =
            std::find_if(plan.variants.begin(), plan.variants.end(), [&](const auto &v) {
              return v.name == study.reference_variant;
            });
        if (found == plan.variants.end())
          {
            std::string names;
            for (std::size_t v = 0; v < plan.variants.size() && v < 6; ++v)
              names += (v ? ", " : "") + plan.variants[v].name;
            if (plan.variants.size() > 6)
              names += ", ...";
            throw InputError::at(study.sweep.file.string(),
                                 0,
                                 "",
                                 "reference: '" + study.reference_variant +
                                     "' is not a variant of the study (its variants: " + names +
                                     ")");
          }
        plan.reference = static_cast<std::size_t>(found - plan.variants.begin());
      }
    else if (study.reference_overrides.empty())
      plan.reference = plan.variants.size(); // stated values only: no reference run
    return {runs, plan};
  }


  Estimate
  estimate_of(const std::vector<double> &samples, const std::optional<double> own_se, bool seeded)
  {
    Estimate e;
    e.n = samples.size();
    if (e.n == 0)
      return {nan, nan, 0};
    e.mean = std::accumulate(samples.begin(), samples.end(), 0.0) / e.n;
    if (e.n == 1)
      e.se = own_se ? *own_se : (seeded ? nan : 0.0);
    else
      {
        double squares = 0;
        for (const double s : samples)
          squares += (s - e.mean) * (s - e.mean);
        e.se = std::sqrt(squares / (e.n - 1) / e.n);
      }
    return e;
  }


  double
  samples_for_relative_error(const Estimate &estimate, const double target)
  {
    if (!std::isfinite(estimate.se) || !std::isfinite(estimate.mean) || estimate.mean == 0 ||
        estimate.n == 0)
      return nan;
    const double ratio = estimate.se / std::abs(estimate.mean) / target;
    // A tiny rounding error of a ratio that is exactly an integer must not add a sample.
    return std::max(1.0, std::ceil(estimate.n * ratio * ratio * (1 - 1e-12)));
  }


  double
  study_error(const StudyErrorKind kind, const double value, const Estimate &reference)
  {
    const double difference = std::abs(value - reference.mean);
    switch (kind)
      {
        case StudyErrorKind::absolute:
          return difference;
        case StudyErrorKind::relative:
          return reference.mean != 0 ? difference / std::abs(reference.mean) : nan;
        case StudyErrorKind::standard_errors:
          return reference.se > 0 ? difference / reference.se : nan;
        case StudyErrorKind::relative_l2:
          break;
      }
    throw std::logic_error("study_error: a curve's error is relative_l2_error()");
  }


  namespace
  {
    /// The points of a curve sorted by x (a force-depth curve is recorded in time order).
    void
    sort_by_x(std::vector<double> &x, std::vector<double> &y)
    {
      std::vector<std::size_t> order(x.size());
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(
          order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
      std::vector<double> xs, ys;
      for (const std::size_t k : order)
        {
          xs.push_back(x[k]);
          ys.push_back(y[k]);
        }
      x = std::move(xs);
      y = std::move(ys);
    }

    /// y(x) of a curve sorted by x, linearly interpolated; x inside [x.front(), x.back()].
    double
    interpolate(const std::vector<double> &xs, const std::vector<double> &ys, const double x)
    {
      const auto upper = std::upper_bound(xs.begin(), xs.end(), x);
      if (upper == xs.end())
        return ys.back();
      const std::size_t k = static_cast<std::size_t>(upper - xs.begin());
      if (k == 0)
        return ys.front();
      const double t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
      return ys[k - 1] + t * (ys[k] - ys[k - 1]);
    }
  } // namespace


  double
  relative_l2_error(std::vector<double> x,
                    std::vector<double> y,
                    std::vector<double> x_ref,
                    std::vector<double> y_ref)
  {
    if (x.size() != y.size() || x_ref.size() != y_ref.size())
      throw std::invalid_argument("relative_l2_error: columns of unequal length");
    if (x_ref.size() < 2)
      return nan;
    sort_by_x(x, y);
    sort_by_x(x_ref, y_ref);
    std::vector<double> xs, difference, reference;
    for (std::size_t k = 0; k < x.size(); ++k)
      if (x[k] >= x_ref.front() && x[k] <= x_ref.back())
        {
          const double r = interpolate(x_ref, y_ref, x[k]);
          xs.push_back(x[k]);
          difference.push_back((y[k] - r) * (y[k] - r));
          reference.push_back(r * r);
        }
    if (xs.size() < 2)
      return nan;
    double num = 0, den = 0;
    for (std::size_t k = 1; k < xs.size(); ++k)
      {
        const double h = xs[k] - xs[k - 1];
        num += 0.5 * h * (difference[k] + difference[k - 1]);
        den += 0.5 * h * (reference[k] + reference[k - 1]);
      }
    return den > 0 ? std::sqrt(num / den) : nan;
  }


  std::vector<bool>
  pareto_front(const std::vector<double> &cost,
               const std::vector<double> &error,
               const std::vector<bool>   &excluded)
  {
    const std::size_t n = cost.size();
    if (error.size() != n || (!excluded.empty() && excluded.size() != n))
      throw std::invalid_argument("pareto_front: lists of unequal length");
    const auto usable = [&](const std::size_t k) {
      return (excluded.empty() || !excluded[k]) && std::isfinite(cost[k]) && cost[k] > 0 &&
             std::isfinite(error[k]);
    };
    // Errors that differ by less than 1e-9 of the largest count as equal: variants whose results
    // differ only by the order of sums (a neighbour-list skin) are then ranked by cost alone.
    double largest = 0;
    for (std::size_t k = 0; k < n; ++k)
      if (usable(k))
        largest = std::max(largest, std::abs(error[k]));
    const double      tolerance = 1e-9 * largest;
    std::vector<bool> front(n, false);
    for (std::size_t k = 0; k < n; ++k)
      {
        if (!usable(k))
          continue;
        bool dominated = false;
        for (std::size_t j = 0; j < n && !dominated; ++j)
          dominated = j != k && usable(j) && cost[j] <= cost[k] &&
                      error[j] <= error[k] + tolerance &&
                      (cost[j] < cost[k] || error[j] < error[k] - tolerance);
        front[k] = !dominated;
      }
    return front;
  }


  namespace
  {
    /// The numeric columns of a CSV table the program wrote (header, numbers, empty fields for
    /// missing values); nullopt if the file or a column is missing.
    std::optional<std::pair<std::vector<double>, std::vector<double>>>
    read_curve(const std::filesystem::path &path,
               const std::string           &x_name,
               const std::string           &y_name)
    {
      std::ifstream in(path);
      std::string   line;
      if (!in || !std::getline(in, line))
        return std::nullopt;
      const std::vector<std::string> header = dealii::Utilities::split_string_list(line, ',');
      const auto                     column = [&](const std::string &name) -> long {
        const auto it = std::find(header.begin(), header.end(), name);
        return it == header.end() ? -1 : static_cast<long>(it - header.begin());
      };
      const long xc = column(x_name), yc = column(y_name);
      if (xc < 0 || yc < 0)
        return std::nullopt;
      std::vector<double> xs, ys;
      while (std::getline(in, line))
        {
          std::vector<std::string> fields;
          std::stringstream        row(line);
          std::string              field;
          while (std::getline(row, field, ','))
            fields.push_back(field);
          if (static_cast<long>(fields.size()) <= std::max(xc, yc))
            continue;
          const auto x = parse_number(fields[xc]), y = parse_number(fields[yc]);
          if (x && y)
            {
              xs.push_back(*x);
              ys.push_back(*y);
            }
        }
      return std::make_pair(xs, ys);
    }

    std::string
    csv_number(const double value)
    {
      return std::isfinite(value) ? format_double(value) : "";
    }

    double
    mean_of_finite(const std::vector<double> &values)
    {
      double sum = 0;
      int    n   = 0;
      for (const double v : values)
        if (std::isfinite(v))
          sum += v, ++n;
      return n ? sum / n : nan;
    }


    /// pareto.png: one panel per observable, cost against error on log-log axes, a marker per
    /// variant, the front as a line; the script is written next to pareto.csv so that it can be
    /// run again by hand: `/usr/bin/python3 plot_pareto.py DIR`.
    const char *const pareto_script = R"PY(#!/usr/bin/python3
# The Pareto fronts of a cellmech study; written by `cellmech study`. Usage: plot_pareto.py DIR
import csv, json, math, os, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import matplotlib.ticker

folder = sys.argv[1]
spec = json.load(open(os.path.join(folder, "pareto_plot.json")))
rows = list(csv.DictReader(open(os.path.join(folder, "pareto.csv"))))

def number(text):
    try:
        value = float(text)
        return value if math.isfinite(value) else None
    except (TypeError, ValueError):
        return None

observables = []
for r in rows:
    if r["observable"] not in observables:
        observables.append(r["observable"])
cost_names = {"cpu": "CPU seconds per run", "wall": "wall seconds per run",
              "solution": "CPU seconds to 5 % relative standard error"}
fig, axes = plt.subplots(1, len(observables), figsize=(5.2 * len(observables), 4.4), squeeze=False)
for ax, name in zip(axes[0], observables):
    points = [r for r in rows if r["observable"] == name]
    drawn = [(number(r["cost_s"]), number(r["error"]), r) for r in points]
    drawn = [(c, e, r) for c, e, r in drawn if c and c > 0 and e is not None and e > 0]
    # Errors at round-off level (a variant whose results equal the reference's but for the order
    # of sums) are drawn at 1e-6 of the largest error, as triangles pointing left.
    floor = 1e-6 * max([e for c, e, r in drawn] or [1])
    drawn = [(c, max(e, floor), r, e < floor) for c, e, r in drawn]
    for c, e, r, clipped in drawn:
        on = r["on_front"] == "1"
        if r["variant"] == spec["reference"] and r["reference_mean"] == "":
            # A curve's reference: its own runs' scatter about their mean curve.
            ax.plot([e], [c], "s", color="0.5", ms=4)
            ax.annotate("reference (its seeds' scatter)", (e, c), fontsize=5, xytext=(3, 2),
                        textcoords="offset points")
            continue
        ax.plot([e], [c], "<" if clipped else "o", color="C3" if on else "C0", ms=6 if on else 4)
        if on:
            label = r["variant"] if len(r["variant"]) <= 30 else r["variant"][:29] + "..."
            ax.annotate(label, (e, c), fontsize=5, xytext=(3, 2), textcoords="offset points")
    front = sorted((e, c) for c, e, r, clipped in drawn if r["on_front"] == "1")
    if front:
        ax.plot([p[0] for p in front], [p[1] for p in front], "-", color="C3", label="Pareto front")
        ax.legend(fontsize=7, loc="best")
    kind = points[0]["error_kind"] if points else ""
    ax.set_xlabel("error of %s (%s)" % (name, kind), fontsize=8)
    ax.set_ylabel(cost_names.get(spec["cost"], spec["cost"]), fontsize=8)
    if drawn:
        ax.set_xscale("log")
        ax.set_yscale("log")
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1, 2, 5)))
            axis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
            axis.set_minor_formatter(matplotlib.ticker.NullFormatter())
fig.suptitle(spec["title"] + ("  (reference run: %s)" % spec["reference"] if spec["reference"] else ""),
             fontsize=8)
fig.tight_layout()
fig.savefig(os.path.join(folder, "pareto.png"), dpi=150)
)PY";


    /// Rank 0 after the runs: the variants' estimates, errors and costs, pareto.csv, pareto.png.
    void
    write_pareto(const StudyFile                    &study,
                 const StudyPlan                    &plan,
                 const SweepPlan                    &sweep_plan,
                 const std::vector<SweepRunOutcome> &outcomes)
    {
      const bool                   has_reference_run = plan.reference < plan.variants.size();
      const std::filesystem::path &output            = sweep_plan.output;
      std::vector<std::string>     notes; // each once, in the order found
      const auto                   note = [&](const std::string &line) {
        if (std::find(notes.begin(), notes.end(), line) == notes.end())
          notes.push_back(line);
      };

      // The samples of one observable over a variant's successful runs.
      const auto scalar = [&](const StudyPlan::Variant &variant, const StudyFile::Observable &o) {
        std::vector<double>   samples;
        std::optional<double> own_se;
        for (const std::size_t r : variant.runs)
          {
            if (!outcomes[r].succeeded)
              continue;
            const auto &results = outcomes[r].results;
            const auto  it      = results.find(o.result);
            const auto  value   = it == results.end() ? std::nullopt : parse_number(it->second);
            if (!value)
              {
                note(sweep_plan.runs[r].name + ": no number '" + o.result +
                     "' in its summary.json results");
                continue;
              }
            samples.push_back(*value);
            if (!o.stderr_result.empty())
              {
                const auto se = results.find(o.stderr_result);
                own_se        = se == results.end() ? std::nullopt : parse_number(se->second);
              }
          }
        return estimate_of(samples, own_se, study.seeds.has_value());
      };
      // The curve of one run, or nullopt with a note.
      const auto curve = [&](const std::size_t r, const StudyFile::Observable &o) {
        const auto c = read_curve(output / sweep_plan.runs[r].name / o.csv, o.x, o.y);
        if (!c)
          note(sweep_plan.runs[r].name + ": no columns '" + o.x + "' and '" + o.y + "' in " +
               o.csv);
        return c;
      };

      // The reference curve of each curve observable: the reference runs' mean, on the first
      // run's x points (each run interpolated; points outside one of them left out).
      std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> reference_curves;
      if (has_reference_run)
        for (const auto &o : study.observables)
          if (!o.csv.empty())
            {
              std::vector<std::pair<std::vector<double>, std::vector<double>>> curves;
              for (const std::size_t r : plan.variants[plan.reference].runs)
                if (outcomes[r].succeeded)
                  if (auto c = curve(r, o); c && c->first.size() >= 2)
                    {
                      sort_by_x(c->first, c->second);
                      curves.push_back(*c);
                    }
              if (curves.empty())
                continue;
              std::vector<double> xs, ys;
              for (std::size_t k = 0; k < curves[0].first.size(); ++k)
                {
                  const double x      = curves[0].first[k];
                  double       sum    = 0;
                  bool         inside = true;
                  for (const auto &c : curves)
                    {
                      inside = inside && x >= c.first.front() && x <= c.first.back();
                      if (inside)
                        sum += interpolate(c.first, c.second, x);
                    }
                  if (inside)
                    {
                      xs.push_back(x);
                      ys.push_back(sum / curves.size());
                    }
                }
              reference_curves[o.result] = {xs, ys};
            }

      struct Row
      {
        std::size_t variant;
        Estimate    estimate{nan, nan, 0};
        Estimate    reference{nan, nan, 0};
        double      error = nan, cpu = nan, wall = nan, samples = nan, solution = nan, cost = nan;
        bool        on_front = false;
      };
      std::vector<std::vector<Row>> table(study.observables.size());
      for (std::size_t k = 0; k < study.observables.size(); ++k)
        {
          const auto &o = study.observables[k];
          Estimate    reference{nan, nan, 0};
          if (o.value)
            reference = {*o.value, o.value_se.value_or(0.0), 0};
          else if (o.csv.empty() && has_reference_run)
            reference = scalar(plan.variants[plan.reference], o);
          for (std::size_t v = 0; v < plan.variants.size(); ++v)
            {
              const auto &variant = plan.variants[v];
              Row         row;
              row.variant   = v;
              row.reference = reference;
              std::vector<double> cpu, wall;
              for (const std::size_t r : variant.runs)
                if (outcomes[r].succeeded)
                  {
                    cpu.push_back(outcomes[r].cpu_seconds);
                    wall.push_back(outcomes[r].wall_seconds);
                  }
              row.cpu  = mean_of_finite(cpu);
              row.wall = mean_of_finite(wall);
              if (o.csv.empty())
                {
                  row.estimate = scalar(variant, o);
                  row.error    = study_error(o.kind, row.estimate.mean, reference);
                  row.samples =
                      samples_for_relative_error(row.estimate, study_target_relative_error);
                  row.solution = row.cpu * row.samples;
                }
              else if (const auto ref = reference_curves.find(o.result);
                       ref != reference_curves.end())
                {
                  // The mean over the variant's runs of each run's error against the reference.
                  std::vector<double> errors;
                  for (const std::size_t r : variant.runs)
                    if (outcomes[r].succeeded)
                      if (const auto c = curve(r, o))
                        errors.push_back(relative_l2_error(
                            c->first, c->second, ref->second.first, ref->second.second));
                  errors.erase(std::remove_if(errors.begin(),
                                              errors.end(),
                                              [](double e) { return !std::isfinite(e); }),
                               errors.end());
                  row.estimate = estimate_of(errors, std::nullopt, study.seeds.has_value());
                  row.error    = row.estimate.mean;
                }
              row.cost = study.cost == "cpu"    ? row.cpu
                         : study.cost == "wall" ? row.wall
                                                : row.solution;
              table[k].push_back(row);
            }
          std::vector<double> cost, error;
          std::vector<bool>   excluded;
          for (const Row &row : table[k])
            {
              cost.push_back(row.cost);
              error.push_back(row.error);
              // The reference run is the reference of the observables without a stated value.
              excluded.push_back(row.variant == plan.reference && !o.value);
            }
          const std::vector<bool> front = pareto_front(cost, error, excluded);
          for (std::size_t v = 0; v < front.size(); ++v)
            table[k][v].on_front = front[v];
        }

      // pareto.csv: one row per variant and observable.
      std::ostringstream csv;
      csv << "variant";
      for (const auto &axis : study.sweep.axes)
        csv << ',' << sweep_csv_field(axis.path);
      csv << ",observable,error_kind,reference_mean,reference_se,mean,se,n,error,cpu_s,wall_s,"
             "seeds_for_5pct,time_to_solution_s,cost_s,on_front\n";
      for (std::size_t k = 0; k < study.observables.size(); ++k)
        for (const Row &row : table[k])
          {
            const auto &variant = plan.variants[row.variant];
            csv << sweep_csv_field(variant.name);
            for (const std::string &value : variant.values)
              csv << ',' << sweep_csv_field(value);
            csv << ',' << sweep_csv_field(study.observables[k].result) << ','
                << kind_name(study.observables[k].kind) << ',' << csv_number(row.reference.mean)
                << ',' << csv_number(row.reference.se) << ',' << csv_number(row.estimate.mean)
                << ',' << csv_number(row.estimate.se) << ',' << row.estimate.n << ','
                << csv_number(row.error) << ',' << csv_number(row.cpu) << ','
                << csv_number(row.wall) << ',' << csv_number(row.samples) << ','
                << csv_number(row.solution) << ',' << csv_number(row.cost) << ','
                << (row.on_front ? 1 : 0) << '\n';
          }
      write_file_atomically(output / "pareto.csv", csv.str());

      JsonValue spec = JsonValue::object();
      spec["cost"]   = JsonValue::string(study.cost);
      spec["reference"] =
          JsonValue::string(has_reference_run ? plan.variants[plan.reference].name : "");
      spec["title"] = JsonValue::string(study.sweep.file.filename().string());
      write_file_atomically(output / "pareto_plot.json", spec.to_string() + "\n");
      write_file_atomically(output / "plot_pareto.py", pareto_script);
      draw_plots(output / "plot_pareto.py", output, false);

      for (const std::string &note : notes)
        std::cout << note << '\n';
      for (std::size_t k = 0; k < study.observables.size(); ++k)
        {
          std::cout << "Pareto front of " << study.observables[k].result << " ("
                    << kind_name(study.observables[k].kind) << " error, cost " << study.cost
                    << "):\n";
          std::vector<const Row *> front;
          for (const Row &row : table[k])
            if (row.on_front)
              front.push_back(&row);
          std::sort(front.begin(), front.end(), [](const Row *a, const Row *b) {
            return a->cost < b->cost;
          });
          for (const Row *row : front)
            {
              std::cout << "  " << plan.variants[row->variant].name << ": error "
                        << std::setprecision(3) << row->error << ", " << row->cpu << " CPU s";
              if (std::isfinite(row->samples))
                std::cout << ", " << row->samples << " x for 5 %: " << row->solution
                          << " CPU s to solution";
              std::cout << std::defaultfloat << '\n';
            }
        }
      std::cout << "Pareto table: " << (output / "pareto.csv").string() << std::endl;
    }
  } // namespace


  int
  study_command(const std::vector<std::string> &arguments)
  {
    const SweepOptions       options = parse_sweep_options(arguments, "study");
    std::optional<StudyFile> study;
    StudyPlan                plan;
    const auto               prepare = [&](const SweepOptions &o) {
      study          = StudyFile::read(o.file);
      auto expansion = expand_study(*study);
      plan           = expansion.second;
      SweepPlan sweep_plan{study->sweep, std::move(expansion.first), {}};
      if (study->seeds)
        sweep_plan.sweep.axes.push_back(*study->seeds);
      for (const SweepRun &run : sweep_plan.runs)
        check_sweep_run(sweep_plan.sweep, run);
      sweep_plan.output = create_sweep_output(o, std::filesystem::path("results") / "studies");
      return sweep_plan;
    };
    const auto gather = [&](const SweepPlan                    &sweep_plan,
                            const std::vector<SweepRunOutcome> &outcomes) {
      write_pareto(*study, plan, sweep_plan, outcomes);
    };
    return run_sweep_plan(options, prepare, gather);
  }
} // namespace cellmech
