# The desktop tools reject bad flags with a clear message and a non-zero exit,
# answer --help with exit 0, and never print PASS having checked nothing.
# Each case: "<what>|<tool>|<args separated by ,>|<fragment of the output>|<fail or ok>".
set(cases
  "parity negative clip count|${PARITY}|--synthetic,-1|not in range 0 to 100000|fail"
  "parity nan threshold|${PARITY}|--synthetic,1,--min-logit-cosine,nan|not a finite number: nan|fail"
  "parity missing dataset|${PARITY}|--dataset,${OUT}/no_dataset,--limit,1|no_dataset|fail"
  "parity without thresholds says so|${PARITY}|--synthetic,1,--synthetic-valid,1,--show,0|nothing checked|ok"
  "parity names what it checked|${PARITY}|--synthetic,1,--synthetic-valid,1,--show,0,--min-logit-cosine,0.1|(checked: min-logit-cosine)|ok"
  "demo frames not a number|${DEMO}|--frames,abc|not in range 0 to 1000000|fail"
  "synth dataset size overflow|${SYNTH}|dataset,--out,${OUT}/ds,--train-per-action,2147483647|not in range 0 to 100000|fail"
  "geometry render help|${RENDER}|--help|usage: sqhoi-geometry-render|ok"
  "geometry render unknown extension|${RENDER}|${OUT}/image.xyz|cannot write|fail")
file(MAKE_DIRECTORY ${OUT})
# Not a video: the demo's one error and nothing from OpenCV, GStreamer or libavformat before it.
string(RANDOM LENGTH 3000 garbage)
file(WRITE ${OUT}/corrupt.mp4 "${garbage}")
execute_process(COMMAND ${DEMO} --video ${OUT}/corrupt.mp4 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                TIMEOUT 120)
string(STRIP "${err}" err_stripped)
if(rc EQUAL 0 OR NOT err_stripped MATCHES "^sqhoi-demo: --video: OpenCV cannot open '[^\n]*'$")
  message(FATAL_ERROR "corrupt video: expected exactly sqhoi-demo's one error line (exit ${rc}):\n${err}")
endif()
message(STATUS "corrupt video: exit ${rc}, one error line")
foreach(c ${cases})
  string(REPLACE "|" ";" fields "${c}")
  list(GET fields 0 what)
  list(GET fields 1 tool)
  list(GET fields 2 args)
  list(GET fields 3 expect)
  list(GET fields 4 outcome)
  string(REPLACE "," ";" args "${args}")
  execute_process(COMMAND ${tool} ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
  if(outcome STREQUAL "fail" AND rc EQUAL 0)
    message(FATAL_ERROR "${what}: exit 0, expected a failure: ${out}${err}")
  endif()
  if(outcome STREQUAL "ok" AND NOT rc EQUAL 0)
    message(FATAL_ERROR "${what}: exit ${rc}, expected 0: ${out}${err}")
  endif()
  string(FIND "${out}${err}" "${expect}" found)
  if(found EQUAL -1)
    message(FATAL_ERROR "${what}: output does not mention '${expect}': ${out}${err}")
  endif()
  message(STATUS "${what}: exit ${rc}, says '${expect}'")
endforeach()
