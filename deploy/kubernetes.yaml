# One edgegrasp-server per pod; the PKI comes from a Secret, models from the image.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: edgegrasp-server
spec:
  replicas: 2
  selector:
    matchLabels: {app: edgegrasp-server}
  template:
    metadata:
      labels: {app: edgegrasp-server}
    spec:
      terminationGracePeriodSeconds: 20   # SIGTERM drains in-flight frames first
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 65532
        runAsGroup: 65532
        fsGroup: 65532
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: server
          image: edgegrasp/server:0.1.0
          # /metrics stays on the pod's loopback (the config's metrics-host = 127.0.0.1): it is
          # unauthenticated and its labels name every device. The kubelet's probes get a listener
          # of their own that serves only /healthz and /readyz (no device data) on the pod IP.
          args: ["--config", "/etc/edgegrasp/edgegrasp-server.conf",
                 "--probe-host", "0.0.0.0", "--probe-port", "9465"]
          ports:
            - {name: robots, containerPort: 7443}
            - {name: probes, containerPort: 9465}
          readinessProbe:
            httpGet: {path: /readyz, port: probes}
            periodSeconds: 2
          livenessProbe:
            httpGet: {path: /healthz, port: probes}
            periodSeconds: 10
            failureThreshold: 3
          # Warm-up (every decoder and the detector once per --warmup-size) runs before /readyz
          # says 200; the liveness probe waits for it instead of killing a slow start.
          startupProbe:
            httpGet: {path: /healthz, port: probes}
            periodSeconds: 2
            failureThreshold: 60
          # A CPU limit equal to the request: the HPA below scales on CPU utilisation of the
          # request, and a burstable inference pod would make that signal meaningless.
          resources:
            requests: {cpu: "2", memory: 1Gi}
            limits: {cpu: "2", memory: 4Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: pki, mountPath: /etc/edgegrasp/pki, readOnly: true}
            - {name: tmp, mountPath: /tmp}
      volumes:
        - name: tmp
          emptyDir: {medium: Memory, sizeLimit: 64Mi}
        - name: pki
          secret: {secretName: edgegrasp-pki, defaultMode: 0440}
---
apiVersion: v1
kind: Service
metadata:
  name: edgegrasp-server
spec:
  selector: {app: edgegrasp-server}
  ports:
    - {name: robots, port: 7443, targetPort: robots}
---
# Only the robots' port is reachable from other pods; the probe port is for the kubelet and a
# balancer's health checks, which come from the node.
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: edgegrasp-server
spec:
  podSelector:
    matchLabels: {app: edgegrasp-server}
  policyTypes: [Ingress]
  ingress:
    - ports:
        - {protocol: TCP, port: 7443}
---
# Scale on CPU: the detector is CPU-bound, one pod serves ~N robots at the frame rate its
# two cores allow (bench/); new pods take new robots, established sessions stay where they are.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: edgegrasp-server
spec:
  scaleTargetRef: {apiVersion: apps/v1, kind: Deployment, name: edgegrasp-server}
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target: {type: Utilization, averageUtilization: 70}
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300   # a robot reconnects after a drain: do not flap
