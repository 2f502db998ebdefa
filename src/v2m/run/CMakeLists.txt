# The concrete pipeline of `video2mesh run`: its config (presets, --config)
# and the stages that wrap the modules' jobs (dense depth, tessellation,
# texturing). Kept apart from src/v2m/pipeline — the mechanism (workspace,
# manifest, stage runner, keyframes) — so that the mechanism's tests build
# without the heavy modules (the sanitizer pass of scripts/test.sh).
v2m_module(run DEPS v2m_pipeline v2m_sfm v2m_dense v2m_tessellate v2m_texture nlohmann_json::nlohmann_json)
