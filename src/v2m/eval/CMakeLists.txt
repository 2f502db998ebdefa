find_package(CGAL REQUIRED)
v2m_module(eval DEPS v2m_core v2m_io ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
# CGAL is used by surface_distance.cc only, behind a plain header. Linked
# PRIVATE so that its interface flags (-frounding-math) stay out of every
# target that links v2m_eval.
target_link_libraries(v2m_eval PRIVATE CGAL::CGAL)
