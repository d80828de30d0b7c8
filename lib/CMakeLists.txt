# The libraries, bottom to top; each links only those below it:
#
#   core       DP record and rectangle rule, errors, bytes, checksums, camera, DP comparison, parallel_for
#   surface    patches, differential geometry, model readers, sampling      (core)
#   simplify   coverage test, simplification, model checks                  (surface)
#   mesh       mesh and point-cloud readers, curvature estimation,
#              simplification against the input                            (surface, simplify)
#   store      the .dps format: header, chunk table, atomic writes, reader  (core)
#   codec      chunk codecs: raw, dpq, Draco and meshopt baselines          (store)
#   builder    model -> sampled, simplified, encoded chunks -> store        (simplify, codec)
#
# so a server links the store without the surface evaluator, and the
# protocol (protocol/, on the store) without Draco.

# dp_add_library(NAME [extra sources] DEPENDS targets... [PRIVATE targets...]):
# lib/NAME/src/*.cpp as the static library dp_NAME (alias dp::NAME, exported
# as dp::NAME), public headers in lib/NAME/include/dp/.
function(dp_add_library name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "DEPENDS;PRIVATE")
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(dp_${name} STATIC ${sources} ${arg_UNPARSED_ARGUMENTS})
  add_library(dp::${name} ALIAS dp_${name})
  set_target_properties(dp_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(dp_${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE src)
  target_link_libraries(dp_${name} PUBLIC ${arg_DEPENDS} PRIVATE ${arg_PRIVATE})
  dp_install(dp_${name})
  install(DIRECTORY include/dp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

add_subdirectory(core)
add_subdirectory(surface)
add_subdirectory(mesh)
add_subdirectory(simplify)
add_subdirectory(store)
add_subdirectory(codec)
add_subdirectory(builder)
