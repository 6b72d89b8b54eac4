safety_spec: earth_imaging
version: 2
