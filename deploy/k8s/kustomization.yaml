# kubectl apply -k deploy/k8s   (add "namespace: NAME" here or pass -n to choose the namespace)
# The training Job is applied on its own (training-job.yaml); servicemonitor.yaml and
# prometheusrule.yaml need the Prometheus Operator's CRDs.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - configmap.yaml
  - pvc.yaml
  - deployment.yaml
  - service.yaml
  - pdb.yaml
  - hpa.yaml
  - servicemonitor.yaml
  - prometheusrule.yaml
images:
  - name: headtrack
    newTag: 0.1.0
