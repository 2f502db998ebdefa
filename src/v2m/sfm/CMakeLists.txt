# Structure from motion for video (spec/sfm-and-range-denoising.md §A.3):
# KLT tracks on the keyframes, geometry of consecutive keyframes on bearing
# vectors (OpenGV), hierarchical bundle adjustment (Ceres), self-calibration.
# v2m_synth: synthetic_tracks.cc (test data with exact ground truth for the
# stage tests) ray-casts the lab scenes.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc video features2d)
find_package(Ceres REQUIRED)
find_package(opengv REQUIRED)
v2m_module(sfm DEPS v2m_core v2m_io v2m_eval v2m_synth ${OpenCV_LIBS} Ceres::ceres opengv
           TEST_DEPS v2m_synth v2m_eval)
