# expect: 3: expected a rulebase: a mapping with keys name, description, inputs, outputs, operators, rules; got a string
# a Python script saved with the wrong extension
import os
os.system("echo executed")
