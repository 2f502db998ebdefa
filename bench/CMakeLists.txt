# Google Benchmark kernels (run by hand; results go into the issue notes).
add_executable(v2m_bench_projection projection_bench.cc)
target_link_libraries(v2m_bench_projection PRIVATE v2m_core benchmark::benchmark benchmark::benchmark_main)

# Binocular SGM against OpenCV StereoSGBM on Middlebury Cones and Aloe (a
# plain program: prints a table, --json for one JSON object per line).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
add_executable(v2m_bench_stereo stereo_bench.cc)
target_link_libraries(v2m_bench_stereo PRIVATE v2m_dense v2m_eval ${OpenCV_LIBS})
target_compile_definitions(v2m_bench_stereo PRIVATE V2M_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Texturing: quality on a synth dataset (PSNR against the frames, wrong views
# against the ground-truth depth) and speed on 1 M triangles × 100 views.
add_executable(v2m_texture_eval texture_eval.cc)
target_link_libraries(v2m_texture_eval PRIVATE v2m_texture)
add_executable(v2m_bench_texture texture_bench.cc)
target_link_libraries(v2m_bench_texture PRIVATE v2m_texture)
# Per-frame cost of RTDQT + LIFT over a sequence (a plain program: the cost per
# frame over the sequence is the measurement, not a kernel's throughput).
add_executable(v2m_bench_tessellate tessellate_bench.cc)
target_link_libraries(v2m_bench_tessellate PRIVATE v2m_tessellate v2m_io)
# Multi-view depth maps on a synthetic dataset: accuracy, time, memory (docs/dense_multiview.md).
add_executable(v2m_bench_dense_multiview dense_multiview_bench.cc)
target_link_libraries(v2m_bench_dense_multiview PRIVATE v2m_dense v2m_eval v2m_io)
# Clean-up of a fused mesh: components, holes, decimation, timed step by step.
add_executable(v2m_bench_mesh_cleanup mesh_cleanup_bench.cc)
target_link_libraries(v2m_bench_mesh_cleanup PRIVATE v2m_tessellate v2m_io)
# KLT tracks of the sfm stage on the synthetic flight: accuracy against the
# ground truth and time per keyframe (a plain program; --json for one object).
add_executable(v2m_bench_sfm_tracking sfm_tracking_bench.cc)
target_link_libraries(v2m_bench_sfm_tracking PRIVATE v2m_sfm v2m_synth)

# Bundle adjustment and hierarchical SfM on synthetic flights of 100–1000
# frames: time, memory, accuracy, SPARSE_SCHUR against ITERATIVE_SCHUR.
add_executable(v2m_bench_sfm_ba sfm_ba_bench.cc)
target_link_libraries(v2m_bench_sfm_ba PRIVATE v2m_sfm v2m_synth)
