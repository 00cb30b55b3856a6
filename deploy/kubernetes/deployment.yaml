# brdfmapd replicas sharing one PostgreSQL database (BRDFMAP_STORE=postgres,
# BRDFMAP_DATABASE_URL from the Secret): each pod is stateless; jobs, uploads and results live in
# the database, and a pod that dies loses its running fits to the others after the lease.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: brdfmapd
  labels:
    app.kubernetes.io/name: brdfmapd
spec:
  replicas: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: brdfmapd
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: brdfmapd
    spec:
      # SIGTERM drains requests in flight (BRDFMAP_DRAIN_GRACE) and keeps queued fits.
      terminationGracePeriodSeconds: 30
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001   # the image's brdfmap user (docker/Dockerfile)
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: brdfmapd
          image: brdfmapd:0.1.0
          imagePullPolicy: IfNotPresent
          ports:
            - name: http
              containerPort: 8080
          env:
            - name: BRDFMAP_HOST
              value: "0.0.0.0"
            - name: BRDFMAP_PORT
              value: "8080"
            - name: BRDFMAP_DATA_DIR
              value: /var/lib/brdfmap
            - name: BRDFMAP_STORE
              value: postgres
            # A pod that stops renewing its leases (killed, cut off) loses its fits after this.
            - name: BRDFMAP_LEASE_SECONDS
              value: "30"
            # Fit workers match the CPU limit: fits are CPU-bound.
            - name: BRDFMAP_WORKERS
              value: "2"
            - name: BRDFMAP_TOKEN_FILE
              value: /run/secrets/brdfmapd/token
            - name: BRDFMAP_DATABASE_URL
              valueFrom:
                secretKeyRef:
                  name: brdfmapd
                  key: database-url
            - name: TMPDIR
              value: /tmp
          resources:
            requests:
              cpu: "2"
              memory: 512Mi
            limits:
              cpu: "2"
              memory: 2Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          # /livez answers while the process serves HTTP; /readyz only while the database
          # answers, and not while draining. Neither needs the token.
          livenessProbe:
            httpGet:
              path: /livez
              port: http
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 5
            timeoutSeconds: 3
            failureThreshold: 2
          startupProbe:
            httpGet:
              path: /livez
              port: http
            periodSeconds: 2
            failureThreshold: 30
          volumeMounts:
            - name: data
              mountPath: /var/lib/brdfmap
            - name: tmp
              mountPath: /tmp
            - name: token
              mountPath: /run/secrets/brdfmapd
              readOnly: true
      volumes:
        # The root filesystem is read-only: everything written goes to these.
        - name: data
          emptyDir:
            sizeLimit: 8Gi
        - name: tmp
          emptyDir:
            sizeLimit: 1Gi
        - name: token
          secret:
            secretName: brdfmapd
            items:
              - key: token
                path: token
