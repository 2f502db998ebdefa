# The resumable pipeline: workspace layout, manifest, content hashes, the
# stage runner that skips completed stages, and keyframe selection. The
# stages of `video2mesh run` beyond frames and sparse (dense, tessellate,
# texture) plug in through Stage from src/v2m/run.
# calcOpticalFlowPyrLK (keyframe parallax) lives in OpenCV's video module.
find_package(OpenCV 4 REQUIRED COMPONENTS video)
v2m_module(pipeline DEPS v2m_core v2m_io ${OpenCV_LIBS} opencv_video nlohmann_json::nlohmann_json)
