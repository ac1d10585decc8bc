"""Settings: the typed settings objects (``settings``), the method names (``methods``) and the
composition of params.yaml from conf/ (``compose``)."""
