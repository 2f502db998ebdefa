# Synthetic scenes with exact ground truth: procedural urban / house / facade /
# interior scenes, UAV flight paths and an indoor walk, Embree ray casting,
# SfM-like sparse points and the dataset writer behind `video2mesh synth`.
find_package(embree 3 REQUIRED)
v2m_module(synth DEPS v2m_io embree)
if(TARGET v2m_synth_synth_cli_test)
  # End-to-end test of `video2mesh synth`: needs the binary.
  add_dependencies(v2m_synth_synth_cli_test video2mesh)
endif()
