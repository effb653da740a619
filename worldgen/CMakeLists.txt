add_library(mineloop_worldgen
  terrain.cpp
  plan.cpp
  plan_ops.cpp      # CGAL polygon set operations (Epeck)
  gvd.cpp           # CGAL segment Delaunay graph: the GVD as a graph
  gvd_graph.cpp
  topology.cpp      # the corridor graph from the GVD
  corridors.cpp
  mesh.cpp          # CGAL constrained Delaunay triangulation
  mesh_check.cpp    # CGAL Polygon_mesh_processing
  mine.cpp
  plan_file.cpp     # plans from mine-map files (GDAL/OGR, GEOS buffers)
  changes.cpp       # what changes between passes: machines, curtains, rubble, falls
)
target_link_libraries(mineloop_worldgen PUBLIC mineloop_common PRIVATE mineloop_warnings mineloop_cgal GDAL::GDAL)
# GCC 12 warns inside CGAL's Polygon_2 (a false -Wmaybe-uninitialized after inlining).
# CGAL's arrangements (behind Polygon_set_2) downcast their DCEL records in a way UBSan's vptr
# check reports inside CGAL's own headers; that one check is off for this file only.
set_source_files_properties(plan_ops.cpp PROPERTIES
  COMPILE_OPTIONS "-Wno-maybe-uninitialized;-fno-sanitize=vptr")
