v2m_module(tessellate DEPS v2m_core v2m_io ${OpenCV_LIBS} TEST_DEPS v2m_eval v2m_synth)
