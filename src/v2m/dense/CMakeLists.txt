# Dense matching: cost volumes and sources, binocular rectified costs (census,
# truncated SAD, NCC), local / dynamic-programming / SGM optimisers with
# portable and AVX2 kernels, disparity post-processing.
v2m_module(dense DEPS v2m_core v2m_io ${OpenCV_LIBS})
# The plane fill segments the image (Felzenszwalb's graph segmentation of
# OpenCV's contrib module ximgproc, libopencv-contrib-dev).
find_package(OpenCV 4 REQUIRED COMPONENTS ximgproc)
target_link_libraries(v2m_dense PRIVATE opencv_ximgproc)
# The data test compares with the eval module's disparity metrics and with
# OpenCV's StereoSGBM (calib3d) as the peer; the other tests need neither.
if(TARGET v2m_dense_stereo_data_test)
  find_package(OpenCV 4 REQUIRED COMPONENTS calib3d)
  target_link_libraries(v2m_dense_stereo_data_test PRIVATE v2m_eval opencv_calib3d)
endif()
