# Deployment tests: the shipped Prometheus, Grafana and Kubernetes files checked against a real
# headtrackd, a real Prometheus and the Kubernetes schemas, plus three replicas on loopback.
# They are shell scripts that need the gRPC service layer and headtrack-probe (deploy/probe).
if(NOT TARGET headtrack::proto)
  return()
endif()

add_subdirectory(${PROJECT_SOURCE_DIR}/deploy/probe ${CMAKE_CURRENT_BINARY_DIR}/probe)

# The replica tests drive streams through the client library, as an application would.
add_executable(deploy_client_streams client_streams.cc)
target_link_libraries(deploy_client_streams PRIVATE headtrack::client Threads::Threads)

# headtrack_deploy_test(<name> <script> [args...]): runs tests/deploy/<script> with bash.
function(headtrack_deploy_test name script)
  add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script} ${ARGN})
  set_tests_properties(${name} PROPERTIES
    ENVIRONMENT "HEADTRACK_SOURCE_DIR=${PROJECT_SOURCE_DIR};HEADTRACK_BIN_DIR=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
    LABELS deploy
    TIMEOUT 600
    # They start several servers and measure spreads; sharing two cores with other tests skews that.
    RUN_SERIAL TRUE)
endfunction()

headtrack_deploy_test(ShippedPrometheusConfigAndRulesPassPromtool promtool_check_test.sh)
headtrack_deploy_test(EveryMetricInAlertsAndDashboardsExistsInARealScrape referenced_metrics_test.sh)
headtrack_deploy_test(PrometheusScrapesTheFrameCounterIncreaseExactly prometheus_scrape_test.sh)
headtrack_deploy_test(HealthProbeSaysServingOnlyOnceAModelServes health_probe_test.sh)
headtrack_deploy_test(KubernetesManifestsValidateStrictlyAgainstTheirSchemas k8s_validate_test.sh)
headtrack_deploy_test(RoundRobinSpreadsThirtyStreamsOverThreeReplicas replicas_test.sh spread)
headtrack_deploy_test(AModelTrainedThroughOneReplicaIsServedByAllThree replicas_test.sh model)
headtrack_deploy_test(DrainingAReplicaMovesItsStreamsAndAnswersEveryFrameOnce replicas_test.sh drain)
