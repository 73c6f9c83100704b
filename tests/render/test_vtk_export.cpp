// VTK XML export for ParaView: the .vtp files read back with VTK's own reader (cells, arrays,
// values, the increment field when there is one), and the .pvd series lists its files.
#include <gtest/gtest.h>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataReader.h>

#include <fstream>
#include <sstream>

#include "engine/rve.hpp"
#include "render/increment_field.hpp"
#include "render/vtk_export.hpp"
#include "tests/render/scene_fixtures.hpp"

namespace gr = granbend::render;
namespace gt = granbend::test;

namespace {

const std::filesystem::path output_dir = std::filesystem::path(GRANBEND_RENDER_TEST_OUTPUT_DIR) / "vtk_export";

vtkSmartPointer<vtkPolyData> read(const std::filesystem::path& path) {
  auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  reader->SetFileName(path.string().c_str());
  reader->Update();
  vtkSmartPointer<vtkPolyData> out = reader->GetOutput();
  return out;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(VtkExport, ParticlesContactsAndBoundariesReadBack) {
  const auto& c = gt::bending_case();
  const gr::Snapshot s = gr::make_snapshot(c.after, &c.boundary, &c.rve, &c.reference);
  // Its own folder: ctest runs the tests of this file in parallel processes, and removing all of
  // output_dir here deleted PvdSeriesListsEveryFrame's files under it while that test ran.
  const std::filesystem::path dir = output_dir / "single";
  std::filesystem::remove_all(dir);
  const gr::VtkFiles files = gr::write_vtk(s, dir, "bend");
  ASSERT_TRUE(std::filesystem::exists(files.particles));

  const auto particles = read(files.particles);
  ASSERT_EQ(particles->GetNumberOfCells(), static_cast<vtkIdType>(s.count()));
  EXPECT_EQ(particles->GetNumberOfPoints(), static_cast<vtkIdType>(s.outline_points.size()));
  EXPECT_EQ(particles->GetNumberOfPolys(), static_cast<vtkIdType>(s.count()));
  vtkCellData* cd = particles->GetCellData();
  for (const char* name : {"id", "shape", "template", "size", "angle", "rotation", "displacement", "velocity", "spin",
                           "role", "coordination", "mobilised_friction"}) {
    ASSERT_NE(cd->GetArray(name), nullptr) << name;
  }
  EXPECT_EQ(cd->GetArray("velocity")->GetNumberOfComponents(), 3);
  for (vtkIdType k = 0; k < particles->GetNumberOfCells(); ++k) {
    const gr::SnapshotParticle& p = s.particles[static_cast<std::size_t>(k)];
    EXPECT_DOUBLE_EQ(cd->GetArray("size")->GetTuple1(k), p.size);
    EXPECT_DOUBLE_EQ(cd->GetArray("rotation")->GetTuple1(k), p.rotation);
    EXPECT_DOUBLE_EQ(cd->GetArray("angle")->GetTuple1(k), p.angle);
    EXPECT_EQ(static_cast<int>(cd->GetArray("role")->GetTuple1(k)), static_cast<int>(p.role));
    EXPECT_DOUBLE_EQ(cd->GetArray("velocity")->GetComponent(k, 0), p.velocity.x());
    EXPECT_DOUBLE_EQ(cd->GetArray("velocity")->GetComponent(k, 1), p.velocity.y());
    EXPECT_EQ(particles->GetCell(k)->GetNumberOfPoints(), static_cast<vtkIdType>(p.outline_count));
  }
  auto* roles = vtkStringArray::SafeDownCast(particles->GetFieldData()->GetAbstractArray("role_names"));
  ASSERT_NE(roles, nullptr);
  EXPECT_EQ(roles->GetValue(static_cast<vtkIdType>(gr::Role::RvePeripheral)), "RVE peripheral");

  const auto contacts = read(files.contacts);
  ASSERT_EQ(contacts->GetNumberOfCells(), static_cast<vtkIdType>(s.contacts.size()));
  vtkCellData* kd = contacts->GetCellData();
  for (const char* name : {"i", "j", "fn", "ft", "normal_force", "tangential_force", "force", "point", "sliding"}) {
    ASSERT_NE(kd->GetArray(name), nullptr) << name;
  }
  for (vtkIdType k = 0; k < contacts->GetNumberOfCells(); ++k) {
    const gr::SnapshotContact& q = s.contacts[static_cast<std::size_t>(k)];
    EXPECT_DOUBLE_EQ(kd->GetArray("fn")->GetTuple1(k), q.fn);
    EXPECT_DOUBLE_EQ(kd->GetArray("normal_force")->GetComponent(k, 0), q.normal_force().x());
    EXPECT_DOUBLE_EQ(kd->GetArray("tangential_force")->GetComponent(k, 1), q.tangential_force().y());
    EXPECT_EQ(kd->GetArray("sliding")->GetTuple1(k) != 0.0, q.sliding);
    double a[3];
    contacts->GetPoint(contacts->GetCell(k)->GetPointId(0), a);
    EXPECT_DOUBLE_EQ(a[0], q.a.x());
  }

  const auto boundaries = read(files.boundaries);
  ASSERT_EQ(boundaries->GetNumberOfCells(), 3);  // chain, RVE through centres, RVE encompassing
  EXPECT_EQ(boundaries->GetCell(0)->GetNumberOfPoints(), static_cast<vtkIdType>(s.flexible_chain.size() + 1));
  EXPECT_EQ(boundaries->GetCellData()->GetArray("boundary")->GetTuple1(1), 1.0);
  EXPECT_EQ(boundaries->GetCell(1)->GetNumberOfPoints(), static_cast<vtkIdType>(s.rve_through_centres.size() + 1));

  // A periodic snapshot: the cell is a boundary.
  const gr::Snapshot periodic = gr::make_snapshot(c.periodic, nullptr, nullptr, nullptr);
  gr::write_boundaries_vtp(periodic, dir / "periodic_boundaries.vtp");
  const auto cell = read(dir / "periodic_boundaries.vtp");
  ASSERT_EQ(cell->GetNumberOfCells(), 1);
  EXPECT_EQ(cell->GetCellData()->GetArray("boundary")->GetTuple1(0), 3.0);
}

TEST(VtkExport, PvdSeriesListsEveryFrame) {
  const auto& c = gt::bending_case();
  const std::filesystem::path dir = output_dir / "series";
  std::filesystem::remove_all(dir);
  gr::VtkSeries series(dir, "run");
  series.add(gr::make_snapshot(c.before, &c.boundary, &c.rve, &c.reference), 0.0);
  const gr::VtkFiles last = series.add(gr::make_snapshot(c.after, &c.boundary, &c.rve, &c.reference), 2.5);
  EXPECT_EQ(series.size(), 2u);
  EXPECT_EQ(last.particles.filename(), "run_particles_000001.vtp");
  for (const char* kind : {"particles", "contacts", "boundaries"}) {
    SCOPED_TRACE(kind);
    const std::string pvd = slurp(series.pvd(kind));
    EXPECT_NE(pvd.find("<VTKFile type=\"Collection\""), std::string::npos);
    // <DataSet timestep="T" group="" part="0" file="F"/>
    std::vector<std::string> times, names;
    auto attribute = [](const std::string& line, const std::string& key) {
      const std::size_t at = line.find(key + "=\"");
      if (at == std::string::npos) return std::string("?");
      const std::size_t from = at + key.size() + 2;
      return line.substr(from, line.find('"', from) - from);
    };
    std::istringstream lines(pvd);
    for (std::string line; std::getline(lines, line);) {
      if (line.find("<DataSet ") == std::string::npos) continue;
      EXPECT_EQ(attribute(line, "part"), "0");
      times.push_back(attribute(line, "timestep"));
      names.push_back(attribute(line, "file"));
    }
    ASSERT_EQ(names.size(), 2u);
    EXPECT_EQ(times[0], "0");
    EXPECT_EQ(times[1], "2.5");
    for (const std::string& n : names) {
      EXPECT_TRUE(std::filesystem::exists(dir / n)) << n;  // relative to the .pvd
      EXPECT_EQ(n.find('/'), std::string::npos);
    }
    EXPECT_GT(read(dir / names[1])->GetNumberOfCells(), 0);
  }
}

TEST(VtkExport, IncrementFieldGoesAlong) {
  const auto& c = gt::bending_case();
  gr::Snapshot s = gr::make_snapshot(c.after, &c.boundary, &c.rve, &c.reference);
  const std::filesystem::path dir = output_dir / "increment";
  std::filesystem::remove_all(dir);
  const auto without = read(gr::write_vtk(s, dir, "plain").particles);
  EXPECT_EQ(without->GetCellData()->GetArray("increment_displacement"), nullptr);
  s.increment = gr::increment_between(c.reference, granbend::snapshot_configuration(c.after), gr::kProbeIncrementLabel);
  const auto particles = read(gr::write_vtk(s, dir, "bend").particles);
  vtkDataArray* du = particles->GetCellData()->GetArray("increment_displacement");
  vtkDataArray* dtheta = particles->GetCellData()->GetArray("increment_rotation");
  ASSERT_NE(du, nullptr);
  ASSERT_NE(dtheta, nullptr);
  EXPECT_EQ(du->GetNumberOfComponents(), 3);
  for (vtkIdType k = 0; k < particles->GetNumberOfCells(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    EXPECT_DOUBLE_EQ(du->GetComponent(k, 0), s.increment->displacement[i].x());
    EXPECT_DOUBLE_EQ(du->GetComponent(k, 1), s.increment->displacement[i].y());
    EXPECT_DOUBLE_EQ(dtheta->GetTuple1(k), s.increment->rotation[i]);
  }
  auto* label = vtkStringArray::SafeDownCast(particles->GetFieldData()->GetAbstractArray("increment_label"));
  ASSERT_NE(label, nullptr);
  EXPECT_EQ(label->GetValue(0), "probe increment");
}
