# The resumable pipeline: workspace layout, manifest, content hashes, the
# stage runner that skips completed stages, and keyframe selection. The
# stages themselves (dense, tessellate, texture) plug in through Stage; the
# run's config (presets, --config) and the reconstruction stages live here.
# calcOpticalFlowPyrLK (keyframe parallax) lives in OpenCV's video module.
find_package(OpenCV 4 REQUIRED COMPONENTS video)
v2m_module(pipeline DEPS v2m_core v2m_io v2m_dense v2m_tessellate v2m_texture ${OpenCV_LIBS} opencv_video
           nlohmann_json::nlohmann_json)
