# dpserve: the Asio TCP server over read-only stores. dp_server holds all of
# it but main(), so the stream tests can run a server in-process.
add_library(dp_server STATIC
  catalog.cpp chunk_scheduler.cpp connection.cpp connection_manager.cpp request_handler.cpp server.cpp
  session_machine.cpp tls_context.cpp token_bucket.cpp)
target_include_directories(dp_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Stores and the protocol only: no surface evaluator, no codec, no Draco.
# TLS through Asio's SSL support over the system's OpenSSL.
find_package(OpenSSL REQUIRED)
target_link_libraries(dp_server PUBLIC dp_protocol asio OpenSSL::SSL)

# The program adds the built-in teapot's catalog, which builds its store with dp::builder.
add_executable(dpserve main.cpp builtin_teapot.cpp)
target_link_libraries(dpserve PRIVATE dp_server dp_builder CLI11::CLI11)
dp_install(dpserve)
