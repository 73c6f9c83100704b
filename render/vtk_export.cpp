#include "render/vtk_export.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataWriter.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace granbend::render {

namespace {

template <class Array>
vtkSmartPointer<Array> named(const char* name, int components, vtkIdType tuples) {
  auto a = vtkSmartPointer<Array>::New();
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(tuples);
  return a;
}

void add_names(vtkPolyData* poly) {
  vtkNew<vtkStringArray> roles;
  roles->SetName("role_names");
  for (int r = 0; r < kRoleCount; ++r) roles->InsertNextValue(std::string(to_string(static_cast<Role>(r))));
  vtkNew<vtkStringArray> shapes;
  shapes->SetName("shape_names");
  for (ShapeKind k : {ShapeKind::Circle, ShapeKind::Oval, ShapeKind::Nobby}) shapes->InsertNextValue(std::string(to_string(k)));
  poly->GetFieldData()->AddArray(roles);
  poly->GetFieldData()->AddArray(shapes);
}

void write(vtkPolyData* poly, const std::filesystem::path& path) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetInputData(poly);
  const std::string name = path.string();
  writer->SetFileName(name.c_str());
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1 || writer->GetErrorCode() != 0) {
    throw std::runtime_error("VTK export: could not write " + name);
  }
}

void set3(vtkDoubleArray* a, vtkIdType k, const Vec2& v) {
  const double t[3] = {v.x(), v.y(), 0.0};
  a->SetTypedTuple(k, t);
}

}  // namespace

void write_particles_vtp(const Snapshot& s, const std::filesystem::path& path) {
  const auto n = static_cast<vtkIdType>(s.count());
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(s.outline_points.size()));
  for (std::size_t k = 0; k < s.outline_points.size(); ++k) {
    points->SetPoint(static_cast<vtkIdType>(k), s.outline_points[k].x(), s.outline_points[k].y(), 0.0);
  }
  vtkNew<vtkCellArray> polys;
  polys->AllocateExact(n, static_cast<vtkIdType>(s.outline_points.size()));
  auto id = named<vtkIntArray>("id", 1, n);
  auto shape = named<vtkIntArray>("shape", 1, n);
  auto templ = named<vtkIntArray>("template", 1, n);
  auto size = named<vtkDoubleArray>("size", 1, n);
  auto angle = named<vtkDoubleArray>("angle", 1, n);
  auto rotation = named<vtkDoubleArray>("rotation", 1, n);
  auto displacement = named<vtkDoubleArray>("displacement", 1, n);
  auto velocity = named<vtkDoubleArray>("velocity", 3, n);
  auto spin = named<vtkDoubleArray>("spin", 1, n);
  auto role = named<vtkIntArray>("role", 1, n);
  auto coordination = named<vtkIntArray>("coordination", 1, n);
  auto mobilised = named<vtkDoubleArray>("mobilised_friction", 1, n);
  std::vector<vtkIdType> ids;
  for (vtkIdType k = 0; k < n; ++k) {
    const SnapshotParticle& p = s.particles[static_cast<std::size_t>(k)];
    ids.resize(p.outline_count);
    for (std::uint32_t i = 0; i < p.outline_count; ++i) ids[i] = p.outline_begin + i;
    polys->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    id->SetValue(k, static_cast<int>(p.id));
    shape->SetValue(k, static_cast<int>(p.kind));
    templ->SetValue(k, p.shape);
    size->SetValue(k, p.size);
    angle->SetValue(k, p.angle);
    rotation->SetValue(k, p.rotation);
    displacement->SetValue(k, p.displacement);
    set3(velocity, k, p.velocity);
    spin->SetValue(k, p.spin);
    role->SetValue(k, static_cast<int>(p.role));
    coordination->SetValue(k, p.coordination);
    mobilised->SetValue(k, p.mobilised_friction);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetPolys(polys);
  for (vtkDataArray* a : std::initializer_list<vtkDataArray*>{id, shape, templ, size, angle, rotation, displacement,
                                                             velocity, spin, role, coordination, mobilised}) {
    poly->GetCellData()->AddArray(a);
  }
  // The increment field, when the snapshot has one of its particles: ParaView's Glyph filter
  // draws the arrows from it (its label in the field data).
  if (s.increment && s.increment->count() == s.count() && s.increment->rotation.size() == s.count()) {
    auto du = named<vtkDoubleArray>("increment_displacement", 3, n);
    auto dtheta = named<vtkDoubleArray>("increment_rotation", 1, n);
    for (vtkIdType k = 0; k < n; ++k) {
      set3(du, k, s.increment->displacement[static_cast<std::size_t>(k)]);
      dtheta->SetValue(k, s.increment->rotation[static_cast<std::size_t>(k)]);
    }
    poly->GetCellData()->AddArray(du);
    poly->GetCellData()->AddArray(dtheta);
    vtkNew<vtkStringArray> label;
    label->SetName("increment_label");
    label->InsertNextValue(s.increment->label);
    poly->GetFieldData()->AddArray(label);
  }
  poly->GetCellData()->SetActiveScalars("role");
  add_names(poly);
  write(poly, path);
}

void write_contacts_vtp(const Snapshot& s, const std::filesystem::path& path) {
  const auto n = static_cast<vtkIdType>(s.contacts.size());
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> lines;
  auto i = named<vtkIntArray>("i", 1, n);
  auto j = named<vtkIntArray>("j", 1, n);
  auto fn = named<vtkDoubleArray>("fn", 1, n);
  auto ft = named<vtkDoubleArray>("ft", 1, n);
  auto normal_force = named<vtkDoubleArray>("normal_force", 3, n);
  auto tangential_force = named<vtkDoubleArray>("tangential_force", 3, n);
  auto force = named<vtkDoubleArray>("force", 3, n);
  auto point = named<vtkDoubleArray>("point", 3, n);
  auto sliding = named<vtkUnsignedCharArray>("sliding", 1, n);
  auto wrapped = named<vtkUnsignedCharArray>("wrapped", 1, n);
  for (vtkIdType k = 0; k < n; ++k) {
    const SnapshotContact& c = s.contacts[static_cast<std::size_t>(k)];
    const vtkIdType a = points->InsertNextPoint(c.a.x(), c.a.y(), 0.0);
    if (c.via_point) {
      const vtkIdType m = points->InsertNextPoint(c.point.x(), c.point.y(), 0.0);
      const vtkIdType b = points->InsertNextPoint(c.b.x(), c.b.y(), 0.0);
      const vtkIdType ids[3] = {a, m, b};
      lines->InsertNextCell(3, ids);
    } else {
      const vtkIdType b = points->InsertNextPoint(c.b.x(), c.b.y(), 0.0);
      const vtkIdType ids[2] = {a, b};
      lines->InsertNextCell(2, ids);
    }
    i->SetValue(k, static_cast<int>(c.i));
    j->SetValue(k, static_cast<int>(c.j));
    fn->SetValue(k, c.fn);
    ft->SetValue(k, c.ft);
    set3(normal_force, k, c.normal_force());
    set3(tangential_force, k, c.tangential_force());
    set3(force, k, c.normal_force() + c.tangential_force());
    set3(point, k, c.point);
    sliding->SetValue(k, c.sliding ? 1 : 0);
    wrapped->SetValue(k, c.wrapped() ? 1 : 0);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetLines(lines);
  for (vtkDataArray* a : std::initializer_list<vtkDataArray*>{i, j, fn, ft, normal_force, tangential_force, force, point,
                                                             sliding, wrapped}) {
    poly->GetCellData()->AddArray(a);
  }
  poly->GetCellData()->SetActiveScalars("fn");
  write(poly, path);
}

void write_boundaries_vtp(const Snapshot& s, const std::filesystem::path& path) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> lines;
  vtkNew<vtkIntArray> kind;
  kind->SetName("boundary");
  auto loop = [&](const std::vector<Vec2>& pts, int code) {
    if (pts.size() < 2) return;
    std::vector<vtkIdType> ids;
    for (const Vec2& v : pts) ids.push_back(points->InsertNextPoint(v.x(), v.y(), 0.0));
    ids.push_back(ids.front());
    lines->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    kind->InsertNextValue(code);
  };
  if (s.has_flexible_boundary) loop(s.flexible_chain, 0);
  if (s.has_rve) {
    loop(s.rve_through_centres, 1);
    loop(s.rve_encompassing, 2);
  }
  if (s.periodic) loop({{s.cell.x0, s.cell.y0}, {s.cell.x1, s.cell.y0}, {s.cell.x1, s.cell.y1}, {s.cell.x0, s.cell.y1}}, 3);
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetLines(lines);
  poly->GetCellData()->AddArray(kind);
  poly->GetCellData()->SetActiveScalars("boundary");
  vtkNew<vtkStringArray> names;
  names->SetName("boundary_names");
  for (const char* b : {"flexible chain", "RVE through centres", "RVE encompassing", "periodic cell"}) names->InsertNextValue(b);
  poly->GetFieldData()->AddArray(names);
  write(poly, path);
}

VtkFiles write_vtk(const Snapshot& s, const std::filesystem::path& directory, const std::string& stem) {
  std::filesystem::create_directories(directory);
  VtkFiles f{directory / (stem + "_particles.vtp"), directory / (stem + "_contacts.vtp"),
             directory / (stem + "_boundaries.vtp")};
  write_particles_vtp(s, f.particles);
  write_contacts_vtp(s, f.contacts);
  write_boundaries_vtp(s, f.boundaries);
  return f;
}

void write_pvd(const std::filesystem::path& pvd, std::span<const PvdEntry> entries) {
  const std::filesystem::path dir = pvd.has_parent_path() ? pvd.parent_path() : std::filesystem::path(".");
  if (pvd.has_parent_path()) std::filesystem::create_directories(dir);
  std::filesystem::path tmp = pvd;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("write_pvd: cannot open " + tmp.string());
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
           "  <Collection>\n";
    for (const PvdEntry& e : entries) {
      std::filesystem::path file = e.file;
      if (file.is_absolute()) {
        std::error_code ec;
        const std::filesystem::path rel = std::filesystem::relative(file, std::filesystem::absolute(dir), ec);
        if (!ec && !rel.empty() && *rel.begin() != "..") file = rel;
      }
      char time[40];
      std::snprintf(time, sizeof time, "%.17g", e.time);
      std::string name = file.generic_string();
      std::string escaped;
      for (char ch : name) {
        switch (ch) {
          case '&': escaped += "&amp;"; break;
          case '<': escaped += "&lt;"; break;
          case '>': escaped += "&gt;"; break;
          case '"': escaped += "&quot;"; break;
          default: escaped += ch;
        }
      }
      out << "    <DataSet timestep=\"" << time << "\" group=\"\" part=\"" << e.part << "\" file=\"" << escaped
          << "\"/>\n";
    }
    out << "  </Collection>\n</VTKFile>\n";
    if (!out.flush()) throw std::runtime_error("write_pvd: cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, pvd);
}

VtkSeries::VtkSeries(std::filesystem::path directory, std::string stem)
    : directory_(std::move(directory)), stem_(std::move(stem)) {}

std::filesystem::path VtkSeries::pvd(const std::string& kind) const { return directory_ / (stem_ + "_" + kind + ".pvd"); }

VtkFiles VtkSeries::add(const Snapshot& s, double time) {
  char index[16];
  std::snprintf(index, sizeof index, "%06zu", particles_.size());
  std::filesystem::create_directories(directory_);
  const VtkFiles renamed{directory_ / (stem_ + "_particles_" + index + ".vtp"),
                         directory_ / (stem_ + "_contacts_" + index + ".vtp"),
                         directory_ / (stem_ + "_boundaries_" + index + ".vtp")};
  write_particles_vtp(s, renamed.particles);
  write_contacts_vtp(s, renamed.contacts);
  write_boundaries_vtp(s, renamed.boundaries);
  particles_.push_back({time, renamed.particles.filename(), 0});
  contacts_.push_back({time, renamed.contacts.filename(), 0});
  boundaries_.push_back({time, renamed.boundaries.filename(), 0});
  write_pvd(pvd("particles"), particles_);
  write_pvd(pvd("contacts"), contacts_);
  write_pvd(pvd("boundaries"), boundaries_);
  return renamed;
}

}  // namespace granbend::render
