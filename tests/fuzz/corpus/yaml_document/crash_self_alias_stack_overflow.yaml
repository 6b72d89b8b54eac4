x=1
scenario: &a [*a]
ver{ion: 1
site:[boul°´Óder
