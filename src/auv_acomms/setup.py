from setuptools import find_packages, setup

package_name = 'auv_acomms'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    extras_require={'test': ['pytest']},
    tests_require=['pytest'],
    zip_safe=True,
    maintainer='AUV formation team',
    maintainer_email='auv-formation@example.com',
    description=open('package.xml').read().split('<description>')[1].split('</description>')[0],
    license='Apache-2.0',
    entry_points={
        'auv_common.components': [
            'acoustic_channel = auv_acomms.channel_node:AcousticChannelNode',
        ],
        'console_scripts': [
            'acoustic_channel = auv_acomms.channel_node:main',
        ],
    },
)
