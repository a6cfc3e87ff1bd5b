# Controller plugin `resolved_rate`.
colearn_add_plugin(colearn_controller_resolved_rate KIND controller SOURCES resolved_rate.cpp LIBRARIES fmt::fmt)

if(COLEARN_BUILD_TESTS)
  colearn_add_test(test_controller_resolved_rate SOURCES test_resolved_rate.cpp)
  add_dependencies(test_controller_resolved_rate colearn_controller_resolved_rate)
endif()
