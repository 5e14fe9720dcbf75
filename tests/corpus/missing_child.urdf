<robot name="r">
<link name="l0"/>
<joint name="j1" type="revolute"><parent link="l0"/><child link="nowhere"/><origin xyz="0.1 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>