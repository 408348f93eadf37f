# segmentation: Horprasert background model, foreground cleanup, person blob, origin cue.
add_library(hdtrack_segmentation
  src/background_model.cpp
  src/shadow_texture.cpp
  src/classify_dispatch.cpp
  src/blob.cpp
  src/components.cpp
  src/origin_cue.cpp
  src/segmenter.cpp
  src/evaluation.cpp
  src/background_estimate.cpp
  src/head_foot.cpp
)
hdtrack_public_library(hdtrack_segmentation segmentation)
hdtrack_build_speed(hdtrack_segmentation PCH_FROM hdtrack_core)
target_link_libraries(hdtrack_segmentation PUBLIC hdtrack_core PRIVATE nlohmann_json::nlohmann_json)

# The classification loop, once per x86-64 level; classify_dispatch.cpp picks at run time.
# -ffp-contract=fast lets the wide variants use FMA (ISO C++ mode turns contraction off).
foreach(level 2 3 4)
  add_library(hdtrack_seg_kernel_v${level} OBJECT src/classify_kernel.cpp)
  target_compile_options(hdtrack_seg_kernel_v${level} PRIVATE -O3 -march=x86-64-v${level} -ffp-contract=fast)
  target_compile_definitions(hdtrack_seg_kernel_v${level} PRIVATE HDTRACK_KERNEL_NAME=ClassifyRangeV${level})
  set_target_properties(hdtrack_seg_kernel_v${level} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_sources(hdtrack_segmentation PRIVATE $<TARGET_OBJECTS:hdtrack_seg_kernel_v${level}>)
endforeach()
