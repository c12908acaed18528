# The host with gcc for x86-64-v2 (SSE4.2): a vector target
# (target::kVectorInt32), so the golden code's convs take their split-weight
# sums here, the path -march=native builds take (the GoogleTest suites build
# for generic x86-64, which takes the int64 product per tap).
set(CMAKE_C_COMPILER gcc)
set(CMAKE_CXX_COMPILER g++)
set(CMAKE_C_FLAGS_INIT "-march=x86-64-v2")
set(CMAKE_CXX_FLAGS_INIT "-march=x86-64-v2")
set(JEZERO_CROSS_PLATFORM hosted)
set(JEZERO_CROSS_NAME host-x86-64-v2)
