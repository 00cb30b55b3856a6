# deploy/kubernetes/ validated offline (kubectl with no cluster, then check_manifests.py).
set(BRDFMAP_DEPLOY_LABEL slow)
if(BRDFMAP_SANITIZE)
  set(BRDFMAP_DEPLOY_LABEL sanitizer)
endif()
add_test(NAME kubernetes_manifests
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/validate_kubernetes.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(kubernetes_manifests PROPERTIES TIMEOUT 300 LABELS ${BRDFMAP_DEPLOY_LABEL})
