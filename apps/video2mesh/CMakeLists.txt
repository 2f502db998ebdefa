add_executable(video2mesh main.cc cmd_info.cc cmd_convert.cc cmd_synth.cc cmd_eval.cc cmd_stereo.cc cmd_texture.cc cmd_tessellate.cc cmd_depth.cc cmd_run.cc cmd_sfm.cc eval_pose_sources.cc)
target_link_libraries(video2mesh PRIVATE v2m_io v2m_eval v2m_synth v2m_dense v2m_texture v2m_tessellate v2m_pipeline v2m_run v2m_report v2m_sfm CLI11::CLI11)
target_compile_definitions(video2mesh PRIVATE V2M_VERSION="${PROJECT_VERSION}")

if(V2M_BUILD_TESTS)
  # End-to-end tests of the CLI binary (exit codes, messages, outputs): one
  # gtest executable per file, run in the source folder, after video2mesh is
  # built. v2m_cli_test(TARGET SOURCE LABEL LIBS...)
  function(v2m_cli_test target source label)
    add_executable(${target} ${source})
    target_link_libraries(${target} PRIVATE ${ARGN} v2m_io v2m_testing)
    add_dependencies(${target} video2mesh)
    gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "${label}"
                         WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  endfunction()
  v2m_cli_test(v2m_cli_test cli_test.cc cli)
  v2m_cli_test(v2m_cli_stereo_test cli_stereo_test.cc cli v2m_dense)
  v2m_cli_test(v2m_cli_tessellate_test cli_tessellate_test.cc cli)
  v2m_cli_test(v2m_cli_run_test cli_run_test.cc cli v2m_pipeline)
  v2m_cli_test(v2m_cli_sfm_test cli_sfm_test.cc cli)
  # `run` with poses for a video, or the SfM's scale from --align-poses / --known-distance.
  v2m_cli_test(v2m_cli_run_scale_test cli_run_scale_test.cc cli v2m_pipeline)
  v2m_cli_test(v2m_cli_eval_poses_test cli_eval_poses_test.cc cli)
  # `run --holdout` and `eval --model` on one synthetic flight and its run.
  v2m_cli_test(v2m_cli_eval_model_test cli_eval_model_test.cc cli)
  # The whole pipeline on a synthetic flight, resumed after SIGINT / SIGKILL:
  # one ctest for the executable, since its tests share one flight and one
  # reference run (per-test processes would redo them, 15 s each).
  add_executable(v2m_cli_run_pipeline_test cli_run_pipeline_test.cc)
  target_link_libraries(v2m_cli_run_pipeline_test PRIVATE v2m_pipeline v2m_io v2m_testing)
  add_dependencies(v2m_cli_run_pipeline_test video2mesh)
  add_test(NAME CliRunPipeline COMMAND v2m_cli_run_pipeline_test WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(CliRunPipeline PROPERTIES LABELS "cli;slow" TIMEOUT 600)
  v2m_cli_test(v2m_cli_data_test cli_data_test.cc data)
  # `video2mesh depth` end to end on a synthetic flight and its bad inputs
  # (label dense; it needs the CLI's synth command for the ground truth).
  v2m_cli_test(v2m_dense_depth_cli_test depth_cli_test.cc dense)
endif()
