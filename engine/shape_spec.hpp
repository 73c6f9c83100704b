#pragma once
// A shape as a preset names it: kind and parameters. Worlds keep the specs of
// their templates so that saved states can rebuild them exactly.
#include "shape.hpp"

namespace granbend {

struct ShapeSpec {
  ShapeKind kind = ShapeKind::Circle;
  OvalParams oval;
  NobbyParams nobby;
};

inline ShapeTemplate make_shape(const ShapeSpec& spec) {
  switch (spec.kind) {
    case ShapeKind::Oval: return make_oval(spec.oval);
    case ShapeKind::Nobby: return make_nobby(spec.nobby);
    case ShapeKind::Circle: break;
  }
  return make_circle();
}

}  // namespace granbend
