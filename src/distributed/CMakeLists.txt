# Scoring and simulation across ranks (processes, machines): the Communicator
# interface and the drivers over it. No MPI here: mpi_communicator.cc is a
# library of its own, linked only by hindsight-mpi (apps/hindsight/).
hindsight_module(NAME distributed
  SOURCES communicator.cc partition.cc score_ranks.cc simulate_ranks.cc wire.cc
  DEPS hindsight::scoring hindsight::sim hindsight::log
  TESTS test/partition_test.cc test/wire_test.cc test/ranks_test.cc
  TEST_DEPS hindsight::io hindsight::prediction)
if(HINDSIGHT_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    add_library(hindsight_distributed_mpi STATIC mpi_communicator.cc)
    target_include_directories(hindsight_distributed_mpi PUBLIC ${PROJECT_SOURCE_DIR}/src)
    # The C API only: Open MPI's C++ bindings (libmpi_cxx) are neither used nor linked.
    target_compile_definitions(hindsight_distributed_mpi PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
    if(MPI_mpi_LIBRARY)
      target_include_directories(hindsight_distributed_mpi PRIVATE ${MPI_CXX_INCLUDE_DIRS})
      target_link_libraries(hindsight_distributed_mpi PUBLIC hindsight_distributed ${MPI_mpi_LIBRARY})
    else()
      target_link_libraries(hindsight_distributed_mpi PUBLIC hindsight_distributed MPI::MPI_CXX)
    endif()
  else()
    message(STATUS "MPI not found: no hindsight-mpi (install libopenmpi-dev for it)")
  endif()
endif()
