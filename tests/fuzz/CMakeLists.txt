# Fuzz targets, one per input format or request conversion, and their corpus replay tests.
# Every build: <target>_replay feeds each file of corpus/<name>/ (the seeds, and the input of every
# crash fixed since) through the target once, as the CTest test FuzzCorpus.<sentence>.
# With HEADTRACK_FUZZ (clang, see the top-level CMakeLists.txt): <target> is also a libFuzzer binary,
# built by the headtrack_fuzzers target and run by scripts/fuzz.sh.
# fuzz_make_seeds regenerates the seed_* files: fuzz_make_seeds tests/fuzz/corpus
set(HEADTRACK_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
add_custom_target(headtrack_fuzzers)

# headtrack_fuzz_target(<name> <test sentence> LIBS <libraries>...): fuzz_<name>.cc, corpus/<name>/.
function(headtrack_fuzz_target name sentence)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(fuzz_${name}_replay fuzz_${name}.cc replay_main.cc)
  target_link_libraries(fuzz_${name}_replay PRIVATE ${ARG_LIBS})
  add_test(NAME FuzzCorpus.${sentence} COMMAND fuzz_${name}_replay ${HEADTRACK_FUZZ_CORPUS}/${name})
  set_tests_properties(FuzzCorpus.${sentence} PROPERTIES LABELS fuzz TIMEOUT 300)
  if(HEADTRACK_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cc)
    target_link_libraries(fuzz_${name} PRIVATE ${ARG_LIBS})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(headtrack_fuzzers fuzz_${name})
  endif()
endfunction()

headtrack_fuzz_target(png_decoder PngDecoderHandlesEverySeedAndRegressionInput LIBS headtrack::core)
headtrack_fuzz_target(biwi BiwiReadersHandleEverySeedAndRegressionInput LIBS headtrack::core)
headtrack_fuzz_target(sequence_json SequenceJsonParserHandlesEverySeedAndRegressionInput LIBS headtrack::core)
headtrack_fuzz_target(labels_csv LabelsCsvParserHandlesEverySeedAndRegressionInput LIBS headtrack::core)
headtrack_fuzz_target(results_csv ResultsCsvParserHandlesEverySeedAndRegressionInput LIBS headtrack::core)
headtrack_fuzz_target(model ModelLoaderHandlesEverySeedAndRegressionInput LIBS headtrack::core)

if(TARGET headtrack::server)
  find_package(Protobuf REQUIRED)
  headtrack_fuzz_target(frame_decoder FrameDecoderHandlesEverySeedAndRegressionInput
    LIBS headtrack::server headtrack::proto)
  headtrack_fuzz_target(track_session TrackSessionHandlesEverySeedAndRegressionInput
    LIBS headtrack::server headtrack::proto protobuf::libprotobuf)
  headtrack_fuzz_target(train_upload TrainUploadConversionHandlesEverySeedAndRegressionInput
    LIBS headtrack::server headtrack::proto protobuf::libprotobuf)

  add_executable(fuzz_make_seeds make_seeds.cc)
  target_link_libraries(fuzz_make_seeds PRIVATE headtrack::core headtrack::proto protobuf::libprotobuf)
endif()
