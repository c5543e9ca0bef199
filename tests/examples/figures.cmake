# The docs-figures check (tests/docs), when it cannot live in tests/CMakeLists.txt (included from CMakeLists.txt).
#
# docs_figures_match: every figure docs/verification.md marks (<!-- fig NAME FORMAT -->value<!-- /fig -->)
# (docs/performance.md's: below) is the latest value the test that computes it recorded
# (fdem::testing::recordFigure, tests/common/figures.hpp, into build/figures/<test executable>.json);
# tests/docs/figures.py --update rewrites the marked values from the results.
#
# Ordering. The recording tests are GoogleTest cases that gtest_discover_tests adds by name at build
# time, so no configure-time set_tests_properties can make them FIXTURES_SETUP. DEPENDS, though, is a
# list of names that ctest resolves when it runs: the check waits for every recording test that is in
# the same run (a whole ./test.sh run: all of them), at no cost to the run's length, since it starts
# when the last of them ends and takes a second. Run on its own (ctest -R docs_figures), the check
# runs first, on its listed tests, each test executable that has no results written since it was
# built; otherwise it reads what the last run recorded. The script also fails when a marked figure
# comes from a test missing from this list, so the list cannot fall behind the tests unnoticed.
#
# docs/performance.md's figures are the benchmarks' (<!-- fig bench.<bench>.<run>.<field> ... -->):
# the check reads them from the committed docs/results/<bench>.json (Google Benchmark's JSON,
# written by tests/perf/run_benchmarks.sh on a Release build) and runs no benchmark, so they need
# no producer here: benchmarks are not timed tests. A doc that quotes a benchmark figure other than
# the committed results' fails here, as a verification figure does.
set(FDEM_FIGURE_PRODUCERS
    test_wave:V1WaveSpeed.PlaneStrain
    test_wave:V1WaveSpeed.PlaneStress
    test_cantilever:V2Cantilever.FirstFrequencyPlaneStress
    test_cantilever:V2Cantilever.FirstFrequencyPlaneStrain
    test_hertz:V3V4Hertz.CylinderOnGlassBlock
    test_hertz:V7StableTimeStep.ContactControlledStepIsStableAtNineTenthsOfTheLimit
    test_energy_drift:V5EnergyDrift.FreeVibrationOfAStrip
    test_time_step:V7StableTimeStep.ComputedLimitMatchesPowerIteration
    test_time_step:V7StableTimeStep.StableBelowUnstableAbove
    test_joints:JointPatch.StretchAcrossUnbrokenJointsIsExactUpToEOverP
    test_joints:V8FractureEnergy.BrokenJointsDissipateGTimesTheirArea
    test_joints:V8FractureEnergy.ViscousJointsAreStableNearTheirStepLimit
    test_joints:V9CrackSpeed.ModeICrackRunsBelowTheRayleighSpeed
    test_joints:V9CrackSpeed.CrackOffTheMeshLinesRoughensAndRunsBelowTheRayleighSpeed
    test_joints:V9CrackSpeed.TerminalSpeedInTheMeasuredRange
    test_joints:V9CrackSpeed.OnDemandCrackRunsBelowTheRayleighSpeedAtThreeMeshSizes
    test_on_demand:V8OnDemand.ModeIDissipatesGIPerFacet
    test_on_demand:V8OnDemand.ModeIIDissipatesGIIPerFacet
    test_on_demand:V8OnDemand.MixedModeDissipatesTheMixityWeightedG
    test_on_demand:OnDemandActivation.UniformTensionOpensFacetsAtTheStrength
    test_on_demand:OnDemandActivation.WeibullFacetsOpenAtTheirOwnStrength
    test_on_demand:OnDemandActivation.OneAndTwoThreadsGiveTheSameBits
    test_on_demand:OnDemandZones.ZoneRadiusChangesNothingOnceTheZoneHoldsTheCracks
    test_fracturing_impact:FracturingImpact.CracksTheOuterPlyAndKeepsTheLedgerAndTheMass
    test_hard_cases:HardCases.ImpactAt100MetresPerSecond
    test_hard_cases:HardCases.ImpactAt300MetresPerSecondFlingsFragments
    test_hard_cases:HardCases.ObliqueImpactAt30Degrees
    test_hard_cases:HardCases.ContactPenaltyOf1000E
    test_hard_cases:HardCases.JointPenaltyOf1000E
    test_hard_cases:HardCases.InterlayerOneElementThick
    test_hard_cases:HardCases.SoftInterlayerStretchedPastDouble
    test_hard_cases:HardCasesOnDemand.ImpactAt100MetresPerSecond
    test_hard_cases:HardCasesOnDemand.ImpactAt300MetresPerSecondFlingsFragments
    test_hard_cases:HardCasesOnDemand.ObliqueImpactAtTheStepLimit
    test_cone:P1HertzianCone.PlaneStrainImpactOpensASymmetricConePair
    test_extrinsic_law:ExtrinsicLaw.FullSeparationDoesExactlyG
    test_extrinsic_law:ExtrinsicLaw.UnloadReloadIsElasticAtFixedDamage
    test_tet_wave:Formulations/V1TetWave.ConfinedPWave/linear
    test_tet_wave:Formulations/V1TetWave.ThinBar/linear
    test_tet_wave:Formulations/V1TetWave.ShearWave/linear
    test_tet_wave:Formulations/V1TetWave.ConfinedPWave/edge_smoothed
    test_tet_wave:Formulations/V1TetWave.ThinBar/edge_smoothed
    test_tet_wave:Formulations/V1TetWave.ShearWave/edge_smoothed
    test_tet_plate:V2TetPlate.FirstFrequencyAgainstElementsThroughTheThickness
    test_tet_plate:V2TetPlate.EdgeSmoothedIsWithinThreePercentWithTwoThroughTheThickness
    test_tet_plate:V2TetPlate.FaceAndNodeSmoothedNeedMoreThanFourThroughTheThickness
    test_tet_energy_drift:Formulations/V5TetEnergyDrift.FreeVibrationOfABar/linear
    test_tet_energy_drift:Formulations/V5TetEnergyDrift.GravityAndDrivenDofsAreExternalWork/linear
    test_tet_patch:Formulations/V6TetPatch.UniformStrainGivesExactStressAndNoInteriorForce/linear
    test_tet_patch:Formulations/V6TetPatch.HeldUniformStrainStaysAtRest/linear
    test_tet_patch:Formulations/V6TetPatch.UniformVelocityGradientStaysAffine/linear
    test_tet_time_step:Formulations/V7TetStableStep.ComputedLimitMatchesPowerIteration/linear
    test_tet_time_step:Formulations/V7TetStableStep.StableBelowUnstableAbove/linear
    test_tet_energy_drift:Formulations/V5TetEnergyDrift.FreeVibrationOfABar/edge_smoothed
    test_tet_energy_drift:Formulations/V5TetEnergyDrift.GravityAndDrivenDofsAreExternalWork/edge_smoothed
    test_tet_patch:Formulations/V6TetPatch.UniformStrainGivesExactStressAndNoInteriorForce/edge_smoothed
    test_tet_patch:Formulations/V6TetPatch.HeldUniformStrainStaysAtRest/edge_smoothed
    test_tet_patch:Formulations/V6TetPatch.UniformVelocityGradientStaysAffine/edge_smoothed
    test_tet_time_step:Formulations/V7TetStableStep.ComputedLimitMatchesPowerIteration/edge_smoothed
    test_tet_time_step:Formulations/V7TetStableStep.StableBelowUnstableAbove/edge_smoothed
    test_tet_hertz:V3V4Hertz3D.SteelBallOnGlassBlock)
set(_fdem_figure_tests)
foreach(producer ${FDEM_FIGURE_PRODUCERS})
  string(REGEX REPLACE "^[^:]*:" "" test_name "${producer}")
  list(APPEND _fdem_figure_tests ${test_name})
endforeach()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
string(REPLACE ";" " " _fdem_figure_producers "${FDEM_FIGURE_PRODUCERS}")
add_test(NAME docs_figures_match
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/docs/figures.py --check
                 --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} --producers "${_fdem_figure_producers}"
                 --bench-results ${CMAKE_SOURCE_DIR}/docs/results
                 ${CMAKE_SOURCE_DIR}/docs/verification.md ${CMAKE_SOURCE_DIR}/docs/performance.md)
set_tests_properties(docs_figures_match PROPERTIES DEPENDS "${_fdem_figure_tests}" TIMEOUT 900)
# The figures check's own study.* path (tests/docs/test_figures.py: markers read from committed
# study results, a missing or null one reported).
add_test(NAME docs_figures_script COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/docs/test_figures.py)
