# The tests that take longest, with their seconds (the larger of Release and sanitized, main
# at 7fb8732, loaded 2-core machine): `ctest -j` starts tests in decreasing COST, so these
# start first and the workers finish together instead of one waiting on a long test started
# last. On a clean clone ctest has no timings of its own (Testing/Temporary/CTestCostData.txt,
# which it prefers once written); without COST it runs tests in the order they were added,
# and the 200 s RRG-Info episode test of the experiment binary started after about 310 s of
# the 680 s of Release test time, so one worker idled at the end.
# A name no longer defined is ignored; a slow new test belongs here once measured.
set(tactex_test_costs
  InfoEpisodeTest.RrgInfoDepthTwoOnTheDrillEndsInTheGoalRegionFarMoreOftenThanRrgGoal=204
  EpisodeTest.TheAdaptiveBeliefAimsTheCansFinalGraspCloserThanTheFixedGrid=88
  FilterExactnessTest.PosteriorsMatchTodaysUpdateOn200RecordedDrillObservations=54
  ObservationModelTest.TreeSearchMatchesABruteForceOnTheBox=47
  EpisodeTest.RrgGoalOnTheCanAtHighUncertaintyBeatsOpenLoop=45
  DiagnosticsTest.TheLongBoxsGraspAloneIsUninformativeAlongItsLengthAndTheSetSuffices=38
  DiagnosticsTest.WithoutTheEndTouchTheSetIsNotSufficientAlongX=29
  NominalObservationsTest.TheTableGivesWhatDirectSimulationGivesAtEveryBeliefCell=20
  EpisodeReproducibilityTest.AnRrgInfoEpisodeDoesNotDependOnTheThreadCount=16
  EpisodeReproducibilityTest.AnRrgInfoEpisodeIsTheSameTwiceAndFromTheCache=15
  cli_synthesize_tests=16
  cli_calibrate_tests=14
  ObservationModelTest.PrunedSearchFindsTheDeepestSampleWithinItsTolerance=13
  RunnerTest.AResumedRunCompletesWithoutDuplicates=12
  ObjectSetTest.SweepsMeetTheObjectWhenTheEstimateIsCentimetresOff=12
  ShippedObjectsTest.EveryGoalFromTheSideOfAnAsymmetricObjectHasAReorientation=11
  RunnerTest.ATrialRerunAloneGivesTheSameResult=10
  RunnerTest.ResultsDoNotDependOnTheNumberOfWorkers=10
  viewer_browser_tests=10
  cli_tests=9
  FilterTest.ContactFarFromEverySurfaceIsDroppedAndTheRestApplied=9
  FilterTest.FingertipContactOnAFaceConcentratesTheBeliefAlongItsNormalOnly=9
  errors_tests=8
  # Sanitized (local run at d579c93: 177 s), with the lock below the first of the two to run.
  LookaheadExactnessTest.TheSearchReturnsWhatTheReferenceReturnsBitForBit=90
)
# Cases that would compile the same planner tables into the build tree's test cache
# (tests/testing/compiled_shipped.h) when it is empty, as on CI's clean clone, share a lock:
# ctest runs them one after the other, so only the first compiles and the others load what
# it wrote. Sanitized, in a run at d579c93 whose test cache lacked the tables, the two
# exactness cases took 177 and 171 s side by side; in Release the first compiles the long
# box's tables in 5.7 s and the second then loads them in 0.14 s.
set(tactex_test_locks
  LookaheadExactnessTest.TheSearchReturnsWhatTheReferenceReturnsBitForBit=long_box_tables
  LookaheadExactnessTest.PosteriorsProbabilitiesAndRiskAreTheReferencesBitForBit=long_box_tables
)
# Tests added here with add_test take COST now; the GoogleTest cases exist only once
# gtest_discover_tests has listed them after the build, so theirs go into a file that ctest
# includes after the discovered tests' files (TEST_INCLUDE_FILES, in order of addition).
set(tactex_discovered_costs "")
foreach(entry IN LISTS tactex_test_costs)
  string(REGEX MATCH "^(.+)=([0-9]+)$" matched "${entry}")
  if(TEST "${CMAKE_MATCH_1}")
    set_tests_properties("${CMAKE_MATCH_1}" PROPERTIES COST ${CMAKE_MATCH_2})
  else()
    string(APPEND tactex_discovered_costs
           "set_tests_properties([==[${CMAKE_MATCH_1}]==] PROPERTIES COST ${CMAKE_MATCH_2})\n")
  endif()
endforeach()
foreach(entry IN LISTS tactex_test_locks)
  string(REGEX MATCH "^(.+)=([a-z_]+)$" matched "${entry}")
  string(APPEND tactex_discovered_costs
         "set_tests_properties([==[${CMAKE_MATCH_1}]==] PROPERTIES RESOURCE_LOCK ${CMAKE_MATCH_2})\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_costs_discovered.cmake "${tactex_discovered_costs}")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
             ${CMAKE_CURRENT_BINARY_DIR}/test_costs_discovered.cmake)
