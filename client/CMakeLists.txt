# headtrack::proto is filled in by the service layer.
