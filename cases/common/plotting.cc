#include "cases/common/plotting.h"

#include "cases/common/result_sink.h"

#include <cstdlib>
#include <iostream>

namespace cellmech
{
  namespace
  {
    std::string
    quoted(const std::string &s)
    {
      std::string q = "'";
      for (const char c : s)
        q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
      return q + "'";
    }
  } // namespace

  bool
  draw_plots(const std::filesystem::path &script,
             const std::filesystem::path &output_directory,
             bool                         quiet)
  {
    // Under mpirun the plots are drawn once, by the rank that wrote the files.
    if (!writes_output())
      return false;
    const std::string python = "/usr/bin/python3";
    if (!std::filesystem::exists(python) || !std::filesystem::exists(script))
      return false;
    if (std::system((python + " -c 'import matplotlib' >/dev/null 2>&1").c_str()) != 0)
      {
        if (!quiet)
          std::cerr << "cellmech: note: python3-matplotlib is not installed, no plots drawn\n";
        return false;
      }
    const std::string command = python + " " + quoted(script.string()) + " " +
                                quoted(output_directory.string()) + " >/dev/null 2>&1";
    const bool ok = std::system(command.c_str()) == 0;
    if (!ok && !quiet)
      std::cerr << "cellmech: note: the plot script " << script.filename().string() << " failed\n";
    return ok;
  }
} // namespace cellmech
