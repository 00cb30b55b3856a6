# A voluntary disruption (node drain, upgrade) keeps at least two replicas serving.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: brdfmapd
  labels:
    app.kubernetes.io/name: brdfmapd
spec:
  minAvailable: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: brdfmapd
