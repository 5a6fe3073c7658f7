apiVersion: 1
providers:
  - name: motionedit
    folder: motionedit
    type: file
    disableDeletion: true
    allowUiUpdates: false
    options:
      path: /var/lib/grafana/dashboards
      foldersFromFilesStructure: false
