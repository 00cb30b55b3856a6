apiVersion: v1
kind: Service
metadata:
  name: brdfmapd
  labels:
    app.kubernetes.io/name: brdfmapd
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: brdfmapd
  ports:
    - name: http
      port: 80
      targetPort: http
