# Dependencies of render/ (VTK 9.1 + OSMesa), found in the scope that include()s this file so
# that the VTK:: imported targets are visible to render/, tests/render/ and app/ alike: include it
# from the top-level CMakeLists.txt, before add_subdirectory(app) (which may call
# granbend_enable_osmesa) and before render/ and tests/render/.
#
#   include(render/render_deps.cmake)   # from the top-level CMakeLists.txt
#   if(GRANBEND_HAVE_RENDER) ... endif()
#
# Sets GRANBEND_HAVE_RENDER, GRANBEND_VTK_MODULES, the imported target granbend::osmesa and the
# function granbend_enable_osmesa(<executable>) (see the bottom of this file).
include_guard(GLOBAL)

# Debian's VTK config names MPI::MPI_C in VTK::mpi; we do not want MPI, so give it an empty target.
if(NOT TARGET MPI::MPI_C)
  add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()

set(GRANBEND_VTK_MODULES
  CommonCore CommonDataModel CommonExecutionModel FiltersSources
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation InteractionStyle
  IOImage   # vtkPNGWriter, vtkPNGReader
  IOXML)    # vtkXMLPolyDataWriter
find_package(VTK 9.1 QUIET COMPONENTS ${GRANBEND_VTK_MODULES})

find_path(GRANBEND_OSMESA_INCLUDE_DIR GL/osmesa.h)
find_library(GRANBEND_OSMESA_LIBRARY NAMES OSMesa OSMesa32 OSMesa16)

if(VTK_FOUND AND GRANBEND_OSMESA_INCLUDE_DIR AND GRANBEND_OSMESA_LIBRARY)
  set(GRANBEND_HAVE_RENDER TRUE)
  if(NOT TARGET granbend::osmesa)
    add_library(granbend::osmesa UNKNOWN IMPORTED)
    set_target_properties(granbend::osmesa PROPERTIES
      IMPORTED_LOCATION "${GRANBEND_OSMESA_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${GRANBEND_OSMESA_INCLUDE_DIR}")
  endif()
  message(STATUS "granbend: rendering enabled (VTK ${VTK_VERSION}, OSMesa ${GRANBEND_OSMESA_LIBRARY})")
else()
  set(GRANBEND_HAVE_RENDER FALSE)
  message(STATUS "granbend: rendering disabled (need libvtk9-dev and libosmesa6-dev; "
                 "VTK_FOUND=${VTK_FOUND}, OSMesa=${GRANBEND_OSMESA_LIBRARY})")
endif()

# granbend_enable_osmesa(<executable>)
#   Makes <executable> able to render headless through OSMesa (granbend::OffscreenFrame):
#   - links the object granbend_osmesa_glue (defines glXGetProcAddressARB / glXGetProcAddress /
#     glewInit overrides, see render/osmesa_glue.cpp) into the executable itself,
#   - ENABLE_EXPORTS so that libGLEW and VTK resolve those symbols to the executable,
#   - puts libOSMesa first among the executable's shared libraries (before glvnd's
#     libOpenGL/libGL), otherwise direct gl* calls go to glvnd and frames come out black,
#   - links the VTK modules render/ uses and runs vtk_module_autoinit for them.
#   Call it before any other target_link_libraries() on the executable, and link granbend::render.
#   OffscreenFrame checks all of this at run time and throws if the glue or the order is missing.
function(granbend_enable_osmesa target)
  get_target_property(_type ${target} TYPE)
  if(NOT _type STREQUAL "EXECUTABLE")
    message(FATAL_ERROR "granbend_enable_osmesa(${target}): only for executables (got ${_type})")
  endif()
  get_target_property(_linked ${target} LINK_LIBRARIES)
  if(_linked)
    message(FATAL_ERROR "granbend_enable_osmesa(${target}) must come before target_link_libraries(${target} ...), "
                        "so that libOSMesa is the first shared library (found: ${_linked})")
  endif()
  set_target_properties(${target} PROPERTIES ENABLE_EXPORTS ON)
  list(TRANSFORM GRANBEND_VTK_MODULES PREPEND "VTK::" OUTPUT_VARIABLE _mods)
  # The VTK modules too: autoinit below references their object factories.
  target_link_libraries(${target} PRIVATE granbend::osmesa granbend_osmesa_glue ${_mods})
  vtk_module_autoinit(TARGETS ${target} MODULES ${_mods})
endfunction()
