# ctest driver for one fuzzer: a fresh working corpus (so every run starts
# from the committed seeds and is repeatable with the fixed seed), a fixed
# time budget, and failure on any finding with the reproducer's path.
#   cmake -DFUZZER=... -DCORPUS=... -DDICT=... -DWORK=... -DSECONDS=20 -P run_fuzzer.cmake
if(NOT EXISTS "${FUZZER}")
  message(FATAL_ERROR "fuzzer ${FUZZER} was not built")
endif()
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/corpus")
set(args -seed=1 -max_total_time=${SECONDS} -max_len=4096 -len_control=0 -timeout=10 -rss_limit_mb=2048
         -print_final_stats=1 -artifact_prefix=${WORK}/)
if(EXISTS "${DICT}")
  list(APPEND args -dict=${DICT})
endif()
set(corpora "${WORK}/corpus")
if(IS_DIRECTORY "${CORPUS}")
  list(APPEND corpora "${CORPUS}")
endif()
execute_process(COMMAND "${FUZZER}" ${args} ${corpora} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  file(GLOB found "${WORK}/crash-*" "${WORK}/leak-*" "${WORK}/timeout-*" "${WORK}/oom-*")
  message(FATAL_ERROR "${FUZZER} found a problem (exit ${rc}); reproduce with\n"
                      "  ${FUZZER} ${found}")
endif()
