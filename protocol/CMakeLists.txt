# dp_protocol: wire messages and framing as pure functions. No sockets, no GL.
file(GLOB protocol_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# On the store (ChunkInfo, StoreHeader), not the codecs: no Draco.
add_library(dp_protocol STATIC ${protocol_sources})
add_library(dp::protocol ALIAS dp_protocol)
set_target_properties(dp_protocol PROPERTIES EXPORT_NAME protocol)
target_include_directories(dp_protocol PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# zstd for PackedModelInfo (protocol 4.2).
target_link_libraries(dp_protocol PUBLIC dp_store PRIVATE zstd::libzstd_shared)
dp_install(dp_protocol)
install(DIRECTORY include/dp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
