// rmxctl plot FILE.dat... --out PNG: learning curves as a PNG, drawn by gnuplot, from whitespace-
// separated numeric columns (the .dat files the reproductions write; '#' lines are comments). One
// column is x, each --y column is a curve (default: every other column). Needs no daemon.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ctl.h"

namespace rmx::ctl {
namespace {

struct Table {
  size_t columns = 0;
  size_t rows = 0;
};

// Checks that `path` holds rows of numbers with the same column count; says which line does not.
Result<Table> ReadTable(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::InvalidArgument(path + ": cannot open");
  Table t;
  std::string line;
  for (long n = 1; std::getline(in, line); n++) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream cells(line);
    size_t c = 0;
    for (std::string cell; cells >> cell; c++) {
      char* end = nullptr;
      std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || *end != '\0')
        return Status::InvalidArgument(path + ":" + std::to_string(n) + ": '" + cell + "' is not a number");
    }
    if (c == 0) continue;
    if (t.columns && c != t.columns)
      return Status::InvalidArgument(path + ":" + std::to_string(n) + ": " + std::to_string(c) + " columns, earlier rows have " +
                                     std::to_string(t.columns));
    t.columns = c;
    t.rows++;
  }
  if (t.rows == 0) return Status::InvalidArgument(path + ": no data rows");
  return t;
}

std::string Quote(const std::string& s) {  // a gnuplot single-quoted string
  std::string out = "'";
  for (char ch : s) out += ch == '\'' ? std::string("''") : std::string(1, ch);
  return out + "'";
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(item);
  return out;
}

}  // namespace

Verb AddPlot(CLI::App& app, Ctl& ctl) {
  struct Opts {
    std::vector<std::string> files;
    std::string out, title, xlabel = "x", ylabel = "y", titles, yrange;
    int x = 1;
    std::vector<int> y;
    bool errorbars = false;
    int width = 900, height = 500;
  };
  auto o = std::make_shared<Opts>();
  Verb v;
  v.sub = app.add_subcommand("plot", "PNG learning curves (gnuplot) from numeric column files such as the reproductions' .dat");
  v.sub->add_option("FILE", o->files, "data files (whitespace-separated numbers, '#' comments)")->required()->check(CLI::ExistingFile);
  v.sub->add_option("--out", o->out, "PNG to write")->required();
  v.sub->add_option("--x", o->x, "x column (1-based)")->capture_default_str()->check(CLI::PositiveNumber);
  v.sub->add_option("--y", o->y, "y columns (1-based; default every column but x)")->delimiter(',');
  v.sub->add_option("--titles", o->titles, "comma-separated curve titles, in order");
  v.sub->add_flag("--errorbars", o->errorbars, "each y column is followed by its standard deviation");
  v.sub->add_option("--title", o->title, "plot title");
  v.sub->add_option("--xlabel", o->xlabel, "x axis label")->capture_default_str();
  v.sub->add_option("--ylabel", o->ylabel, "y axis label")->capture_default_str();
  v.sub->add_option("--yrange", o->yrange, "y range as MIN:MAX");
  v.sub->add_option("--width", o->width, "width in pixels")->check(CLI::Range(100, 10000))->capture_default_str();
  v.sub->add_option("--height", o->height, "height in pixels")->check(CLI::Range(100, 10000))->capture_default_str();
  v.run = [&ctl, o] {
    std::vector<std::string> titles = Split(o->titles);
    Json series = Json::array();
    std::string plot;
    size_t curve = 0;
    for (const auto& file : o->files) {
      auto t = ReadTable(file);
      if (!t.ok()) return std::fprintf(stderr, "rmxctl: %s\n", t.status().message().c_str()), 2;
      if (size_t(o->x) > t->columns)
        return std::fprintf(stderr, "rmxctl: %s has %zu columns, no x column %d\n", file.c_str(), t->columns, o->x), 2;
      std::vector<int> ys = o->y;
      if (ys.empty())
        for (int c = 1; c <= int(t->columns); c += o->errorbars && c != o->x ? 2 : 1)
          if (c != o->x) ys.push_back(c);
      for (int c : ys) {
        if (c < 1 || size_t(c + (o->errorbars ? 1 : 0)) > t->columns)
          return std::fprintf(stderr, "rmxctl: %s has %zu columns, no y column %d%s\n", file.c_str(), t->columns, c,
                              o->errorbars ? " with its deviation" : ""), 2;
        const std::string title = curve < titles.size() ? titles[curve]
                                  : std::filesystem::path(file).stem().string() + " col " + std::to_string(c);
        plot += std::string(plot.empty() ? "plot " : ", ") + Quote(file) + " using " + std::to_string(o->x) + ":" + std::to_string(c) +
                (o->errorbars ? ":" + std::to_string(c + 1) + " with yerrorlines" : " with linespoints") + " title " + Quote(title);
        series.push_back({{"file", file}, {"x", o->x}, {"y", c}, {"title", title}, {"points", t->rows}});
        curve++;
      }
    }
    std::string script = "set terminal pngcairo size " + std::to_string(o->width) + "," + std::to_string(o->height) + "\n" +
                         "set output " + Quote(o->out) + "\nset xlabel " + Quote(o->xlabel) + "\nset ylabel " + Quote(o->ylabel) +
                         "\nset key outside right\nset grid\n";
    if (!o->title.empty()) script += "set title " + Quote(o->title) + "\n";
    if (!o->yrange.empty()) script += "set yrange [" + o->yrange + "]\n";
    script += plot + "\n";
    FILE* gp = popen("gnuplot 2>&1", "w");
    if (!gp) return std::fprintf(stderr, "rmxctl: cannot run gnuplot\n"), 1;
    std::fputs(script.c_str(), gp);
    const int status = pclose(gp);
    std::error_code ec;
    const auto size = std::filesystem::file_size(o->out, ec);
    if (status != 0 || ec || size == 0)
      return std::fprintf(stderr, "rmxctl: gnuplot failed (exit status %d); is gnuplot installed (scripts/install-deps.sh)?\n", status), 1;
    if (ctl.json) return PrintJson({{"png", o->out}, {"bytes", size}, {"series", series}}), 0;
    std::cout << "wrote " << o->out << " (" << size << " bytes, " << series.size() << " curve(s))\n";
    return 0;
  };
  return v;
}

}  // namespace rmx::ctl
