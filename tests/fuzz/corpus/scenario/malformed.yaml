scenario: earth_imaging
version: 1
site: [boulder
