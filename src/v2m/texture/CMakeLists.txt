# Texturing (dissertation Sec. 5.4 and beyond): visibility by ray casting
# (+ the 2·eps depth test), view selection (the dissertation's criterion or
# an MRF labelling solved by alpha-expansion graph cuts), global colour
# adjustment, atlas packing, OBJ/GLB/PLY export and a textured renderer for
# evaluation. Embree is included by ray_caster.cc only, tinygltf by
# gltf_writer.cc only (Debian ships it as a shared library with stb inside).
find_package(embree 3 REQUIRED)
find_package(TinyGLTF REQUIRED)
# Tests that need synthetic data run `video2mesh synth` (no link to v2m_synth).
v2m_module(texture DEPS v2m_io ${OpenCV_LIBS} TBB::tbb embree TinyGLTF::TinyGLTF)
# The interoperability test loads the exported OBJ and GLB with Debian's
# assimp (a real reader, independent of our writers); without the package
# the test skips.
find_package(assimp QUIET)
if(TARGET v2m_texture_model_writer_test AND TARGET assimp::assimp)
  target_link_libraries(v2m_texture_model_writer_test PRIVATE assimp::assimp)
  target_compile_definitions(v2m_texture_model_writer_test PRIVATE V2M_HAVE_ASSIMP=1)
endif()
# End-to-end tests run the CLI binary (texture and synth subcommands).
foreach(t texture_cli_test texture_psnr_test render_evaluation_test)
  if(TARGET v2m_texture_${t})
    add_dependencies(v2m_texture_${t} video2mesh)
  endif()
endforeach()
