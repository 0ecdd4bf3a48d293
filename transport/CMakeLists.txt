# transport: records over Fast DDS (and the in-memory twin). Fast DDS is a
# PRIVATE dependency: no Fast DDS header is reachable from transport's public
# headers; the generated IDL types and internal/dds_adapter.cc are the only
# code that sees it.

# IDL types, generated at build time by fastddsgen into the build tree.
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(_idl ${CMAKE_CURRENT_SOURCE_DIR}/idl/budvln_wire.idl)
set(_gen_srcs ${_gen}/budvln_wire.cxx ${_gen}/budvln_wirePubSubTypes.cxx)
add_custom_command(
  OUTPUT ${_gen_srcs} ${_gen}/budvln_wire.h ${_gen}/budvln_wirePubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
  COMMAND ${BUDVLN_FASTDDSGEN} -replace -d ${_gen} ${_idl}
  DEPENDS ${_idl}
  COMMENT "fastddsgen: generating DDS types from budvln_wire.idl"
  VERBATIM)

# The built-in QoS profiles: configs/dds/budvln.xml compiled into the library.
set(_xml ${CMAKE_SOURCE_DIR}/configs/dds/budvln.xml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_xml})
file(READ ${_xml} BUDVLN_BUILTIN_PROFILES_XML)
configure_file(internal/builtin_profiles.cc.in ${_gen}/builtin_profiles.cc @ONLY)

# Generated code is third-party style: built without our -Werror warnings,
# but with the same ISA and sanitizer flags.
add_library(budvln_transport_wire OBJECT ${_gen_srcs})
target_include_directories(budvln_transport_wire PUBLIC ${_gen})
target_link_libraries(budvln_transport_wire PRIVATE fastcdr fastrtps)
target_compile_options(budvln_transport_wire PRIVATE ${BUDVLN_ISA_FLAGS} ${BUDVLN_SAN_FLAGS} -w)
set_target_properties(budvln_transport_wire PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB _transport_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.cc)
budvln_library(transport
  SRCS ${_transport_srcs} ${_gen}/builtin_profiles.cc $<TARGET_OBJECTS:budvln_transport_wire>
  DEPS budvln::core
  PRIVATE_THIRD_PARTY fastrtps fastcdr)
target_include_directories(budvln_transport PRIVATE ${_gen})
