# scripts/slurm/budvln.sbatch on a one-node Slurm cluster the test starts on
# localhost (munged, slurmctld, slurmd; needs root and Debian's Slurm, which
# scripts/install-deps installs). Not under the sanitizers: label nosan.
if(TARGET budvln)
  add_test(NAME slurm.OneNodeJobOfALearnerAndTwoActors
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/one_node_job.sh $<TARGET_FILE:budvln>)
  set_tests_properties(slurm.OneNodeJobOfALearnerAndTwoActors PROPERTIES
    LABELS "slurm;nosan" TIMEOUT 600)
endif()
