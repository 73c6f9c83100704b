#include "assembly_csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <vector>

#include "input_error.hpp"
#include "text_file.hpp"

namespace granbend {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(line);
  while (std::getline(in, cur, ',')) {
    const auto b = cur.find_first_not_of(" \t\r"), e = cur.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? std::string() : cur.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double parse_number(const std::string& text, const std::string& where, const char* column) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || ptr != end || !std::isfinite(v))
    throw InputError(where + ", column '" + column + "': expected a finite number, got '" + text + "'");
  return v;
}

}  // namespace

World import_assembly_csv(const std::string& path, const WorldParams& params, const ShapeLibrary& shapes) {
  std::ifstream file(path);
  if (!file) throw InputError(path + ": cannot open the assembly file");
  std::ostringstream text;
  text << file.rdbuf();
  return parse_assembly_csv(text.str(), path, params, shapes);
}

World parse_assembly_csv(const std::string& text, const std::string& path, const WorldParams& params,
                         const ShapeLibrary& shapes) {
  std::istringstream in(text);
  check_params(params);
  World world;
  world.params = params;
  world.cell.periodic = false;
  std::string line;
  int line_no = 0;
  bool header = false;
  std::vector<std::string> columns;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = path + ":" + std::to_string(line_no);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (line[0] == '#') {
      const auto pos = line.find("cell:");
      if (pos != std::string::npos) {
        std::istringstream cell(line.substr(pos + 5));
        double lx = 0, ly = 0;
        if (!(cell >> lx >> ly) || !(lx > 0) || !(ly > 0) || !std::isfinite(lx) || !std::isfinite(ly))
          throw InputError(where + ": expected '# cell: Lx Ly' with two positive lengths");
        world.cell.periodic = true;
        world.cell.lx = lx;
        world.cell.ly = ly;
      }
      continue;
    }
    if (!header) {
      columns = split(line);
      const std::vector<std::string> required{"shape", "size", "x", "y", "angle"};
      for (std::size_t k = 0; k < required.size(); ++k)
        if (columns.size() <= k || columns[k] != required[k])
          throw InputError(where + ": expected the header 'shape,size,x,y,angle[,vx,vy,spin]'");
      if (columns.size() != 5 && columns.size() != 8)
        throw InputError(where + ": expected 5 or 8 columns in the header, got " + std::to_string(columns.size()));
      header = true;
      continue;
    }
    const std::vector<std::string> f = split(line);
    if (f.size() != columns.size())
      throw InputError(where + ": expected " + std::to_string(columns.size()) + " fields, got " +
                       std::to_string(f.size()));
    const ShapeSpec* spec = f[0] == "circle" ? &shapes.circle
                            : f[0] == "oval" ? &shapes.oval
                            : f[0] == "nobby" ? &shapes.nobby
                                              : nullptr;
    if (!spec) throw InputError(where + ", column 'shape': expected circle, oval or nobby, got '" + f[0] + "'");
    const double size = parse_number(f[1], where, "size");
    if (!(size > 0)) throw InputError(where + ", column 'size': expected a positive size, got '" + f[1] + "'");
    const Vec2 pos{parse_number(f[2], where, "x"), parse_number(f[3], where, "y")};
    const double angle = parse_number(f[4], where, "angle");
    std::uint32_t k = 0;
    try {
      k = add_particle(world, find_or_add_shape(world, *spec), size, pos, angle);
    } catch (const std::invalid_argument& e) {  // e.g. a size whose mass under- or overflows
      throw InputError(where + ": cannot add the particle: " + e.what());
    }
    if (f.size() == 8) {
      world.particles.vx[k] = parse_number(f[5], where, "vx");
      world.particles.vy[k] = parse_number(f[6], where, "vy");
      world.particles.w[k] = parse_number(f[7], where, "spin");
    }
  }
  if (!header) throw InputError(path + ": no header line 'shape,size,x,y,angle[,vx,vy,spin]' found");
  if (world.particles.count() == 0) throw InputError(path + ": the assembly has no particles");
  update_time_step(world);
  return world;
}

void export_assembly_csv(const World& world, const std::string& path) {
  std::ostringstream out;
  out << std::setprecision(17);
  out << "# granbend assembly v1\n";
  if (world.cell.periodic) out << "# cell: " << world.cell.lx << ' ' << world.cell.ly << '\n';
  out << "shape,size,x,y,angle,vx,vy,spin\n";
  const Particles& p = world.particles;
  for (std::size_t i = 0; i < p.count(); ++i)
    out << to_string(world.shapes[p.shape[i]].kind) << ',' << p.size[i] << ',' << p.x[i] << ',' << p.y[i] << ','
        << p.theta[i] << ',' << p.vx[i] << ',' << p.vy[i] << ',' << p.w[i] << '\n';
  write_file_atomically(path, out.str());
}

void export_contacts_csv(const World& world, const std::string& path) {
  std::ostringstream out;
  out << std::setprecision(17);
  out << "i,j,group_i,group_j,x,y,nx,ny,overlap,fn,ft,sliding\n";
  for (const Contact& c : world.contacts)
    out << c.i << ',' << c.j << ',' << c.group_i << ',' << c.group_j << ',' << c.point.x() << ',' << c.point.y() << ','
        << c.normal.x() << ',' << c.normal.y() << ',' << c.overlap << ',' << c.fn << ',' << c.ft << ','
        << (c.sliding ? 1 : 0) << '\n';
  write_file_atomically(path, out.str());
}

}  // namespace granbend
