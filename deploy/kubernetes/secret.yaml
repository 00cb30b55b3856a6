# The bearer token clients send and the database the replicas share. Replace both values
# before applying (or create the Secret from files: see docs/scale-out.md); never commit real ones.
apiVersion: v1
kind: Secret
metadata:
  name: brdfmapd
  labels:
    app.kubernetes.io/name: brdfmapd
type: Opaque
stringData:
  token: "replace-with-a-long-random-token"
  database-url: "postgresql://brdfmap:replace-me@postgres:5432/brdfmap?sslmode=require"
