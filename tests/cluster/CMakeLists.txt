set_property(DIRECTORY PROPERTY LABELS cluster)
# A sweep as a Slurm array job on a private one-node cluster (docs/cluster.md). Needs root and
# slurm-wlm + munge (tools/setup.sh); fails with a message otherwise (`ctest -LE cluster` skips it).
# It takes both CPUs of the machine (the node has 2) for about 15 s.
add_test(NAME cluster_slurm_sweep
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep_test.sh $<TARGET_FILE:aoval> ${PROJECT_SOURCE_DIR})
set_tests_properties(cluster_slurm_sweep PROPERTIES TIMEOUT 180 PROCESSORS 2 LABELS "e2e;slow" COST 1000
  ENVIRONMENT "AOVAL_NO_PROGRESS=1")
