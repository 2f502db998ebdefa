find_package(CGAL REQUIRED)
v2m_module(tessellate DEPS v2m_core v2m_io ${OpenCV_LIBS} TEST_DEPS v2m_eval v2m_synth)
# CGAL is used by mesh_simplify_cgal.cc (behind mesh_cleanup.h) and
# tetrahedra.cc (behind tetrahedra.h) only. Linked
# PRIVATE so that its interface flags (-frounding-math) stay out of every
# target that links v2m_tessellate.
target_link_libraries(v2m_tessellate PRIVATE CGAL::CGAL)
