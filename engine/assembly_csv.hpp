#pragma once
// Assembly CSV, for exchange with other DEM codes (format "granbend assembly v1"):
//
//   # granbend assembly v1
//   # cell: 32.5 32.5            <- optional: periodic cell [0,Lx) x [0,Ly); absent = open
//   shape,size,x,y,angle,vx,vy,spin
//   circle,1.0312,0.52,3.1,0.0,0,0,0
//
// shape is circle, oval or nobby (parameters from the ShapeSpecs given to the
// importer), size the equivalent diameter, angle in radians, spin the angular
// velocity. vx, vy, spin may be omitted (= 0). Other lines starting with '#'
// are comments. Contacts export as a second CSV (one row per contact).
#include <string>

#include "world.hpp"

namespace granbend {

struct ShapeLibrary {  // the specs used for each shape name
  ShapeSpec circle{ShapeKind::Circle, {}, {}};
  ShapeSpec oval{ShapeKind::Oval, {}, {}};
  ShapeSpec nobby{ShapeKind::Nobby, {}, {}};
};

// Throws InputError naming the file, line and column on bad input.
World import_assembly_csv(const std::string& path, const WorldParams& params, const ShapeLibrary& shapes = {});
// The same from the file's text; `path` names it in errors (the fuzz target's entry).
World parse_assembly_csv(const std::string& text, const std::string& path, const WorldParams& params,
                         const ShapeLibrary& shapes = {});
void export_assembly_csv(const World& world, const std::string& path);
// i,j,group_i,group_j,x,y,nx,ny,overlap,fn,ft,sliding for the last force evaluation.
void export_contacts_csv(const World& world, const std::string& path);

}  // namespace granbend
