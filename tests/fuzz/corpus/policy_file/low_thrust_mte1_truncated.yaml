# corvus policy file (format 1): a trained policy and everything needed to fly it.
# Weights: whitespace-separated C99 hexadecimal floats (exact), in the parameter layout
# of policy/network/network_spec.hpp. Other numbers: shortest exact decimals.
corvus_policy: 1
scenario: "low_thrust"
code_version: "5cbc216-dirty"
steps_trained: 4999168
seed: 1
evaluation_score: .nan
observation:
  names: ["r_x", "r_y", "r_z", "v_x", "v_y", "v_z", "m", "t"]
  normalization:
    mean: [0, 0, 0, 0, 0, 0, 0, 0]
    var: [1, 1, 1, 1, 1, 1, 1, 1]
    count: 0
    epsilon: 0
    clip: 10
action:
  head: gaussian
  names: ["delta_v_x", "delta_v_y", "delta_v_z"]
network:
  observation_size: 8
  action_size: 3
  hidden: [64, 64]
  activation: tanh
  actor: |
    0x1.2adcebf875d24p-1 0x1.38d1ed1924a6p-2 -0x1.0bf57f0c40282p-3 0x1.9a47e4f1966bp-3
    -0x1.b6841bdb763c5p-7 -0x1.df206791e18e4p-3 -0x1.bec0421d8b41cp-5 -0x1.ca4f3ff80e6e4p-2
    0x1.81522e88416a8p-6 -0x1.155f09bab9147p-3 -0x1.1dcc42537a987p-3 0x1.999a288ad1173p-5
    -0x1.755214afb0badp-1 -0x1.05d9dae19049p-3 -0x1.95ea8cf1e5f9ap-4 0x1.55943858c4b34p-1
    -0x1.8756cfde39fp-2 -0x1.cf7bca940255bp-3 -0x1.02c9f463151aep-5 -0x1.770d5e331fed9p-6
    0x1.5f565c572c3edp-2 0x1.350710023b83fp-2 -0x1.9fe7df6d80077p-4 -0x1.0c628ad2ed25ap-3
    -0x1.5e5585b0e692ap-5 0x1.243ea7f9e698dp-4 -0x1.373c4dbd4f7cfp-2 -0x1.ef16d101fdc73p-2
    -0x1.f6c747ee60c79p-4 -0x1.78d7f3645de99p-2 0x1.f0b44d92ff1f5p-4 -0x1.7013ee23c0d84p-3
    0x1.fb2fec8358c29p-3 0x1.db8a5177b5821p-3 -0x1.03961a3588f9bp-1 0x1.cc335f4ecd685p-3
    -0x1.1d3366ad2927bp-6 0x1.193ddbfda76aep-4 0x1.a84af07b83514p-3 -0x1.80e458106723dp-4
    -0x1.24889088c0e5fp-2 -0x1.755c4f68c28p-3 -0x1.fc8295e90bbcp-3 0x1.f6b7966e9aa9ap-4
    -0x1.fd638656682dcp-8 -0x1.822b092531b26p-4 -0x1.1b6033a73f555p-6 0x1.95b76115574c6p-3
    -0x1.df7e9c1ff3258p-3 0x1.5cb5fe8dab0e3p-3 0x1.e257ba431188fp-4 -0x1.cd9801ddb01bfp-9
    0x1.b6258be43f4ffp-2 -0x1.0c161df921cf6p-3 0x1.bb0b7ea810384p-6 0x1.f87a60bfc2e19p-5
    -0x1.65a664f467a3dp-5 -0x1.91e3f4c20e502p-2 -0x1.490d719a7f60cp-4 0x1.cfe9d276bf608p-6
    -0x1.8311d6710ee03p-2 0x1.19a17da744e97p-3 0x1.e1d99891b1123p-3 0x1.0cd8d5a9f04ecp-1
    0x1.b0bdd39e913fap-4 -0x1.1044cd6c1de57p-3 -0x1.592f1a9c0d1dcp-2 -0x1.362aee2cb31ebp-8
    0x1.3768c3dbbc66fp-6 0x1.debd2853dca73p-3 -0x1.8925c3e449c58p-3 -0x1.eaefed0be149dp-2
    -0x1.91a21e53e2115p-4 0x1.7a7b91e5474cp-4 0x1.da8a5a3d97174p-7 0x1.4177d44f87ebdp-4
    0x1.1122fbcc0403cp-5 -0x1.2435e6b06b08fp-2 0x1.535b2e3bdef3cp-2 0x1.a29e14d25a4cbp-3
    -0x1.372793b31b7f9p-4 0x1.6c32d76f54f08p-4 0x1.68dd64adc007ap-5 0x1.860acb2499153p-2
    -0x1.758f61a5fa91fp-3 0x1.f4420566a89f1p-10 -0x1.324c84f3500ffp-2 -0x1.914003b16b897p-3
    0x1.094c6ac1be088p-3 0x1.461663fd0948cp-5 -0x1.45101d753f7e6p-2 -0x1.0e467554e2179p-3
    -0x1.22b72514946ccp-1 0x1.28042b5ae492ap-2 -0x1.69940d4636171p-5 0x1.642d818f0067ap-5
    0x1.10bab7100161dp-2 -0x1.fa8c6ecafcfc7p-5 0x1.a1484a89504cdp-3 0x1.2fb3505147bcep-2
    -0x1