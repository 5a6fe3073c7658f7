# Soft-DTW targets (plain C++, no LibTorch).
#
# The recursion kernel (kernel_body.inc) is compiled more than once, each time
# with different instruction-set flags and into its own namespace, and the
# best variant is chosen at run time (dispatch.cc). Only those kernel objects
# get ISA flags; the rest of the library is built for the default target, so
# the library runs on any x86-64 CPU (and on other architectures with the
# generic variant only).
set(MOTIONEDIT_SOFTDTW_SOURCES
  softdtw.cc
  target_mode.cc
  reference.cc
  dispatch.cc
  parallel_for.cc
  kernel_baseline.cc
)

set(MOTIONEDIT_SOFTDTW_X86 OFF)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64|x64)$"
   AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(MOTIONEDIT_SOFTDTW_X86 ON)
endif()

if(MOTIONEDIT_SOFTDTW_X86)
  list(APPEND MOTIONEDIT_SOFTDTW_SOURCES kernel_avx2.cc)
  # AVX2+FMA for this one object only. Contraction to FMA is allowed here
  # (the project builds with -std=c++17, which otherwise turns it off).
  set_source_files_properties(kernel_avx2.cc PROPERTIES
    COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=fast")
endif()

add_library(motionedit_softdtw STATIC ${MOTIONEDIT_SOFTDTW_SOURCES})
target_link_libraries(motionedit_softdtw
  PUBLIC absl::status absl::statusor absl::str_format Threads::Threads)
if(MOTIONEDIT_SOFTDTW_X86)
  target_compile_definitions(motionedit_softdtw PRIVATE MOTIONEDIT_SOFTDTW_HAVE_AVX2=1)
endif()
set_target_properties(motionedit_softdtw PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(MOTIONEDIT_BUILD_BENCHES)
  add_executable(softdtw_bench bench_softdtw.cc)
  target_link_libraries(softdtw_bench PRIVATE motionedit_softdtw absl::str_format absl::flags absl::flags_parse absl::flags_usage)
endif()
