# libFuzzer harnesses (clang only): scripts/fuzz.sh configures build/fuzz with them.
foreach(h fuzz_scenario fuzz_numeric)
  add_executable(${h} ${h}.cpp)
  target_link_libraries(${h} PRIVATE massx_core)
  target_link_options(${h} PRIVATE -fsanitize=fuzzer)
endforeach()
